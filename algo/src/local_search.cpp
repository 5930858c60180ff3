// LocalPoseSearch (local_search.h): a grid over the window, the eq. 9 overlap of an even subsample.
#include "hybridloc/algo/local_search.h"

#include <cmath>

namespace hybridloc::algo {

// Whether a ray of node n's scan within kSeenBearingDeg of p's bearing reaches kSeenMarginMm past p (or
// has no return: free to the laser's range), so that the robot at p stands in free space the node saw.
bool layout_has_seen(const MapNode& n, const Point2& p) {
  if (n.scan_mm.empty()) return false;
  const double bearing = std::atan2(p.y_mm, p.x_mm);
  const double reach = std::hypot(static_cast<double>(p.x_mm), static_cast<double>(p.y_mm)) + kSeenMarginMm;
  const double range2 = reach * reach;
  bool any = false;
  for (const Point2& q : n.scan_mm) {
    if (std::fabs(wrap_angle_rad(std::atan2(q.y_mm, q.x_mm) - bearing)) > kSeenBearingDeg * kPi / 180.0)
      continue;
    any = true;
    if (static_cast<double>(q.x_mm) * q.x_mm + static_cast<double>(q.y_mm) * q.y_mm > range2) return true;
  }
  return !any;  // no return near that bearing: nothing stopped the beams before their range
}

bool map_has_seen(const Map& map, std::uint16_t node, const Pose2& pose) {
  const Point2 p{static_cast<float>(pose.x_mm), static_cast<float>(pose.y_mm)};
  if (layout_has_seen(map.node(node), p)) return true;
  for (const MapEdge& e : map.edges()) {
    if (e.from != node && e.to != node) continue;
    const std::uint16_t other = e.from == node ? e.to : e.from;
    const Pose2 node_in_other = e.from == node ? inverse(e.to_in_from) : e.to_in_from;
    if (layout_has_seen(map.node(other), transform(node_in_other, p))) return true;
  }
  return false;
}

Status LocalPoseSearch::search(const Map& map, std::uint16_t node, Span<const Point2> scan_mm,
                               const Pose2& around, FinePoseEstimator& scorer, Pose2* best,
                               std::uint32_t* best_overlap) {
  if (best == nullptr || best_overlap == nullptr) return Status::kInvalidArgument;
  if (scan_mm.empty()) return Status::kEmptyInput;
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (node >= map.node_count()) return Status::kOutOfRange;
  subsample_for_search(scan_mm, &subsample_);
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
