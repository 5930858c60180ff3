// LocalPoseSearch (local_search.h): a grid over the window, the eq. 9 overlap of an even subsample.
#include "hybridloc/algo/local_search.h"

#include <cmath>

namespace hybridloc::algo {

Status LocalPoseSearch::search(const Map& map, std::uint16_t node, Span<const Point2> scan_mm,
                               const Pose2& around, FinePoseEstimator& scorer, Pose2* best,
                               std::uint32_t* best_overlap) {
  if (best == nullptr || best_overlap == nullptr) return Status::kInvalidArgument;
  if (scan_mm.empty()) return Status::kEmptyInput;
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (node >= map.node_count()) return Status::kOutOfRange;
  subsample_.clear();
  const std::size_t n = scan_mm.size() < kLaserSearchScanPoints ? scan_mm.size() : kLaserSearchScanPoints;
  for (std::size_t i = 0; i < n; ++i) (void)subsample_.push_back(scan_mm[i * scan_mm.size() / n]);
  const int steps = static_cast<int>(kLocalSearchRadiusMm / kLocalSearchStepMm);
  const int turns = static_cast<int>(kLocalSearchHalfTurnDeg / kLocalSearchStepDeg);
  const double distinct2 = static_cast<double>(kLocalSearchDistinctMm) * kLocalSearchDistinctMm;
  *best_overlap = 0;
  for (int ix = -steps; ix <= steps; ++ix) {
    for (int iy = -steps; iy <= steps; ++iy) {
      const double dx = ix * static_cast<double>(kLocalSearchStepMm);
      const double dy = iy * static_cast<double>(kLocalSearchStepMm);
      if (dx * dx + dy * dy < distinct2) continue;
      for (int it = -turns; it <= turns; ++it) {
        const Pose2 p{
            around.x_mm + dx, around.y_mm + dy,
            wrap_angle_rad(around.theta_rad + it * static_cast<double>(kLocalSearchStepDeg) * kPi / 180.0)};
        const Result<std::uint32_t> o = scorer.overlap_count(map, node, subsample_.span(), p);
        if (!o.ok()) return o.status();
        if (o.value() > *best_overlap) {
          *best_overlap = o.value();
          *best = p;
        }
      }
    }
  }
  return *best_overlap > 0 ? Status::kOk : Status::kNoCandidates;
}

}  // namespace hybridloc::algo
