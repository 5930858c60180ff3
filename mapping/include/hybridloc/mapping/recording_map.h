// The map builder: a hybrid map from a mapper's recording (recording.h) alone.
// - Node layouts: the scan taken at each node point.
// - Node poses and arcs: scan matching along the walk and loop closures at the node points
//   (scan_graph.h); arcs join consecutive nodes, nodes whose drawn regions share a boundary and nodes
//   whose computed places share a free boundary.
// - Node regions: as the mapper drew them (RecordedNode::region_mm); a node without a drawing gets
//   one computed from the node points and the scans (node_regions.h).
// - Landmarks: the features the mapper labelled at a node, one model per label; a part of an object
//   seen in two adjacent views enters once; an object's strongest algo::kMaxFeaturesPerObject are kept.
// docs/decisions.md, "Maps from the mapper's recordings". Called by host_sim's build_map and
// `hybridloc-map build --recording`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/base/status.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping {

struct RecordingMapOptions {
  std::uint64_t seed = 1;  // the scan matcher's filter
  int landmark_min_features = 11;
  // Two places sharing at least this much boundary get an arc.
  double min_shared_boundary_mm = 100.0;
};

struct RecordingMapReport {
  struct NodeEntry {
    std::string name;
    std::vector<std::string> objects;  // labels of the node's landmarks
    std::vector<int> object_feature_counts;
    std::size_t scan_points = 0;
  };
  struct ArcEntry {
    std::uint16_t from = 0, to = 0;
    algo::Pose2 to_in_from;
  };
  std::vector<NodeEntry> nodes;
  std::vector<ArcEntry> arcs;
  std::size_t scans = 0;
  std::size_t steps_matched = 0;   // consecutive scans joined by a match
  std::size_t steps_odometry = 0;  // ... by odometry alone (the match was refused)
  std::size_t steps_turned = 0;    // of the matched: only from a guess turned off the odometry's
  std::size_t steps_blind = 0;     // steps between scans without odometry (matched without a guess)
  std::size_t steps_searched = 0;  // of those: by the laser grid search
  std::size_t closures = 0;        // node scans matched to walk scans near them
  std::size_t duplicates_dropped = 0;
  std::size_t computed_regions = 0;  // nodes the mapper drew no region for
  // When the build fails: which node, object or arc, and the localizer's limit it hit.
  std::string failure;
};

// Clears *map, fills and finalizes it.
Status build_map_from_recording(const Recording& rec, const RecordingMapOptions& options, algo::Map* map,
                                RecordingMapReport* report = nullptr);

}  // namespace hybridloc::mapping
