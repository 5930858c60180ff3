// The hybrid map: a topological graph of nodes; each node keeps a spatial layout
// (a 360° laser scan in the node frame) and the objects seen from it (features
// with 3D positions in the node frame). All storage is static: a Map is several
// megabytes and must live in static storage, never on the stack.
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/grid_image.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct MapObject {
  Label label;
  std::uint16_t node = 0;           // the node whose frame the features are in
  std::uint16_t first_feature = 0;  // index into Map::features()
  std::uint16_t feature_count = 0;
  Point3 centroid_mm;  // mean of the object's feature positions, node frame
};

struct MapNode {
  Label name;
  StaticVector<Point2, kMaxScanPoints> scan_mm;             // spatial layout, node frame
  StaticVector<std::uint16_t, kMaxObjectsPerNode> objects;  // indices into Map::objects()
  // The area this node stands for (node frame, mm), as the mapper drew it; may be
  // empty. The Localizer uses it to hand a pose over to the node whose area holds it.
  StaticVector<Point2, kMaxRegionVertices> region_mm;
  // Where the mapper stood: the node frame in the map frame (the world frame the map was
  // built in); the identity unless set. Not used by localization; tools draw and export by it.
  Pose2 pose_in_map;
};

// Relative pose of node `to` in the frame of node `from` (the topological arc).
struct MapEdge {
  std::uint16_t from = 0;
  std::uint16_t to = 0;
  Pose2 to_in_from;
};

// Two objects with one label whose centroids are farther apart than this are two objects (twins);
// closer, one object seen from two node points (stereo depth differs by a few hundred mm at range).
inline constexpr double kTwinSeparationMm = 1500.0;
inline constexpr std::size_t kTwinProbeFeatures = 32;
inline constexpr float kTwinDescriptorDistance = 0.6f;
inline constexpr float kTwinMatchFraction = 0.6f;
inline constexpr float kTwinRatioTest = 0.8f;

class Map {
 public:
  void clear();

  // A name or label that is not UTF-8 is refused (kParseError): labels are written into the answers.
  Status add_node(const char* name, Span<const Point2> scan_mm, std::uint16_t* index_out = nullptr);
  Status add_object(std::uint16_t node, const char* label, Span<const Feature> features,
                    std::uint16_t* index_out = nullptr);
  Status add_edge(std::uint16_t from, std::uint16_t to, const Pose2& to_in_from);
  // The node's area as a simple polygon of >= 3 vertices in the node frame.
  Status set_node_region(std::uint16_t node, Span<const Point2> polygon_mm);
  // The node frame in the map frame (MapNode::pose_in_map).
  Status set_node_pose(std::uint16_t node, const Pose2& pose_in_map);
  // Index of the node whose area holds `pose_in_from` (a pose in node `from`'s frame),
  // with the pose expressed in that node's frame; kNoCandidates when none does.
  Status node_holding(std::uint16_t from, const Pose2& pose_in_from, std::uint16_t* node,
                      Pose2* pose_in_node) const;
  // Validates the map and builds the grid images. Must be called before use.
  Status finalize();
  bool finalized() const { return finalized_; }

  std::size_t node_count() const { return nodes_.size(); }
  const MapNode& node(std::size_t i) const { return nodes_[i]; }
  std::size_t object_count() const { return objects_.size(); }
  const MapObject& object(std::size_t i) const { return objects_[i]; }
  Span<const Feature> features() const { return features_.span(); }
  Span<const Feature> features_of(std::size_t object) const {
    const MapObject& o = objects_[object];
    return Span<const Feature>(features_.data() + o.first_feature, o.feature_count);
  }
  Span<const MapEdge> edges() const { return edges_.span(); }
  // Pose of node `to` in node `from`'s frame through the graph, if connected.
  Status relative_pose(std::uint16_t from, std::uint16_t to, Pose2* to_in_from) const;
  // Whether another object of the map is its twin (after finalize()): at another place (its centroid
  // more than kTwinSeparationMm away through the arcs, or in a node not connected to this one) with
  // the same label, or looking the same (at least kTwinMatchFraction of kTwinProbeFeatures evenly
  // chosen features have a descriptor within kTwinDescriptorDistance among the other's probes). The
  // same object seen from two node points is not a twin of itself.
  bool has_twin(std::size_t object) const { return twin_of(object) >= 0; }
  // That twin's object index (the first found), or -1 (also before finalize()).
  int twin_of(std::size_t object) const {
    return finalized_ && object < objects_.size() ? twin_[object] : -1;
  }
  const NodeGrids& grids() const { return grids_; }
  // Number of add_* calls refused because a capacity was reached.
  std::uint32_t overflow_count() const { return overflow_count_; }

 private:
  StaticVector<MapNode, kMaxNodes> nodes_;
  StaticVector<MapObject, kMaxObjects> objects_;
  StaticVector<Feature, kMaxMapFeatures> features_;
  StaticVector<MapEdge, kMaxEdges> edges_;
  NodeGrids grids_;
  std::int16_t twin_[kMaxObjects] = {};
  bool elsewhere(const MapObject& a, const MapObject& b) const;
  float look_alike_fraction(const MapObject& a, const MapObject& b) const;
  std::uint32_t overflow_count_ = 0;
  bool finalized_ = false;
};

}  // namespace hybridloc::algo
