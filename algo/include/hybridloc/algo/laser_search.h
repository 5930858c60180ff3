// Laser-only global search: when the camera gives nothing to recognize, every node of the map is a
// candidate. For each node, a grid of poses over the node's area (its region polygon, or a disc of
// kLaserSearchRadiusMm around the node point when it has none) is scored by the eq. 9 overlap of the
// robot's scan with the node's grid image; the best distinct poses become the fine pose's seeds.
// Called by Localizer::localize_laser_only().
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/tuning.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// The scan points the grid searches score: at most kLaserSearchScanPoints, evenly spread over the scan.
using LaserSearchSubsample = StaticVector<Point2, kLaserSearchScanPoints>;
void subsample_for_search(Span<const Point2> scan_mm, LaserSearchSubsample* out);

struct LaserSearchConfig {
  float step_mm = 150.0f;          // grid step in x and y
  float step_deg = 6.0f;           // heading step
  float distinct_mm = 400.0f;      // two seeds of a node closer than this ...
  float distinct_deg = 20.0f;      // ... and than this are the same place
  std::size_t seeds_per_node = 3;  // at most, before the overall cap of kMaxFineSeeds
};

struct LaserSearchSeed {
  FineSeed seed;
  std::uint32_t overlap = 0;  // eq. 9 overlap count of the subsampled scan at seed.coarse
};

class LaserGlobalSearch {
 public:
  // Fills `out` with the best distinct poses over all nodes, best first (at most its capacity).
  // kEmptyInput for an empty scan, kInvalidArgument for a step <= 0, kCapacityExceeded when a
  // node's grid would exceed kLaserSearchMaxPosesPerNode (the node's area is too large for the step).
  Status search(const Map& map, Span<const Point2> scan_mm, const LaserSearchConfig& config,
                FinePoseEstimator& scorer, VectorRef<LaserSearchSeed>& out);

  // Best overlap of each node in the last search (0 for a node never scored).
  std::uint32_t node_best(std::size_t node) const { return node < kMaxNodes ? node_best_[node] : 0; }

 private:
  LaserSearchSubsample subsample_;
  StaticVector<LaserSearchSeed, kMaxFineSeeds * 4> pool_;
  std::uint32_t node_best_[kMaxNodes] = {};
};

}  // namespace hybridloc::algo
