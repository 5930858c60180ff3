// What the mapper recorded: the robot's own sensor data along a mapping walk, and nothing of the
// world's truth. The robot drives from node point to node point; every scan it takes on the way is
// kept with its odometry pose; at each node point (a place the mapper chose), and at the node's stations
// (other places it stood at for that node), it also takes the camera's pan directions, and the mapper
// labels the objects it wants as landmarks in those views.
// The map builder (recording_map.h) makes the map from this alone. Written and read by
// recording_file.h (docs/recording-format.md); made in the simulator by host_sim (sim/mapper_walk.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping {

struct RecordedScan {
  // The robot pose by odometry when the scan was taken (the odometry frame: where odometry started).
  // Drifts; the map builder only trusts its increments between consecutive scans as a first guess.
  algo::Pose2 odometry;
  std::vector<algo::Point2> points_mm;  // both lasers, robot frame
  // false: recorded without odometry (an MCAP recording without /odom); `odometry` is then meaningless
  // and the scan graph matches the scan to the one before it without a guess. The text format always
  // has odometry. (Last, so that RecordedScan{odometry, points} still initializes.)
  bool has_odometry = true;
};

struct RecordedView {
  // `scan` of a view taken standing at the node point (the node's own scan).
  static constexpr std::size_t kAtNodePoint = static_cast<std::size_t>(-1);
  double pan_rad = 0.0;  // the pan/tilt mount's angles when the view was taken
  double tilt_rad = 0.0;
  // Where the robot stood for this view: kAtNodePoint, or an index into Recording::scans, the scan
  // taken at one of the node's stations (a place the mapper also stood at for this node).
  std::size_t scan = kAtNodePoint;
  // Which sweep of the node took it: 0 the node point's, k >= 1 the k-th station's (MCAP recordings
  // name it; the text format leaves 0 and says it by `scan`).
  std::uint32_t station = 0;
};

struct RecordedFeature {
  algo::Feature feature;  // descriptor and 3D position in the robot frame where its view was taken
  std::size_t view = 0;   // index into RecordedNode::views
  float strength = 0.0f;  // the keypoint's detector response (0 when the camera gives none)
  // The keypoint in its view's rectified left image, px (negative: not known, as in the text format).
  float u_px = -1.0f;
  float v_px = -1.0f;
  std::string label;  // the mapper's label of the object it lies on; empty: not labelled
};

struct RecordedNode {
  std::string name;      // at most 15 bytes, unique
  std::size_t scan = 0;  // index into Recording::scans: the scan taken standing at the node point
  std::vector<RecordedView> views;
  std::vector<RecordedFeature> features;
  // The area the node stands for as the mapper drew it on the floor plan: a simple polygon in the map
  // frame. Empty: the map builder computes it from the node points and scans.
  std::vector<algo::Point2> region_mm;
};

// The index into Recording::scans of the scan taken where `view` (a view of `node`) was taken.
inline std::size_t scan_of(const RecordedNode& node, const RecordedView& view) {
  return view.scan == RecordedView::kAtNodePoint ? node.scan : view.scan;
}

struct Recording {
  std::string source;  // free text: what was mapped (a world's name)
  // Where the mapper put the first node point on its floor plan: the first node's frame in the map
  // frame (the frame of map drawings, exports and the firmware's map_x_mm). Identity: the map frame
  // is the first node's frame.
  algo::Pose2 origin;
  std::vector<RecordedScan> scans;  // in the order taken
  std::vector<RecordedNode> nodes;  // in the order visited
};

}  // namespace hybridloc::mapping
