// The scans of a recording joined by scan matching: each scan matched to the one before it (the
// odometry step as the first guess; without odometry, the step before, the identity and a laser grid
// search), node scans matched to every scan the walk took near them, and each walk scan to the nearest
// earlier walk scans (loop closures). Every scan's pose comes from a least-squares pose graph over all
// links (pose_graph.h; the first node's scan fixed), started from the shortest chain of links; a
// closure the others contradict is dropped. Private to the mapping layer; used by recording_map.cpp.
#pragma once

#include <cstddef>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping::detail {

struct ScanLink {
  std::size_t a = 0, b = 0;
  algo::Pose2 b_in_a;            // scan b's frame in scan a's frame
  float inlier_fraction = 0.0f;  // of b's points within 50 mm of a's layout at b_in_a
  bool matched = false;          // false: the odometry step (identity without odometry), when matching failed
};

struct ScanGraphStats {
  std::size_t steps_matched = 0;
  std::size_t steps_odometry = 0;  // consecutive scans whose match was refused
  std::size_t steps_turned = 0;    // of the matched: kept only from a guess turned off the odometry's
  std::size_t steps_blind = 0;     // consecutive scans without odometry (matched without a guess)
  std::size_t steps_searched = 0;  // of those: the laser grid search was needed
  std::size_t closures_tried = 0;
  std::size_t closures = 0;
  std::size_t closures_dropped = 0;  // of those: rejected by the pose graph's robust step
  std::size_t graph_iterations = 0;
};

class ScanGraph {
 public:
  // Matches the recording's scans (a few hundred fine-pose runs). Scans with no points are joined by
  // odometry alone.
  void build(const Recording& rec, std::uint64_t seed);

  // Every scan's pose in scan `from`'s frame, from the optimized graph; identity poses for an index
  // out of range.
  std::vector<algo::Pose2> poses_from(std::size_t from) const;

  // The same through the cheapest chain of links alone (a refused match costs as much as 8 matched
  // ones): the pose graph's first guess. A built graph reaches every scan: consecutive scans are
  // always linked.
  std::vector<algo::Pose2> chained_poses_from(std::size_t from) const;

  const std::vector<ScanLink>& links() const { return links_; }
  const ScanGraphStats& stats() const { return stats_; }

 private:
  void optimize(std::size_t fixed);

  std::vector<ScanLink> links_;
  std::vector<algo::Pose2> optimized_;              // every scan in the fixed scan's frame
  std::vector<std::vector<std::size_t>> adjacent_;  // link indices per scan
  ScanGraphStats stats_;
};

}  // namespace hybridloc::mapping::detail
