// Local re-search: a converged pose whose node layout explains little of the scan may be an alias of
// the layout (a corridor's next door, a room's furniture one seat over) that the filter reached from
// a rough coarse pose. The window around it is searched on a grid, scored by the eq. 9 overlap of a
// subsample of the scan, for the best pose distinct from it; the localizer then runs the fine pose
// from there and keeps whichever explains more of the scan. Called by Localizer::localize().
#pragma once

#include <cstdint>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/laser_search.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/tuning.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// Whether a beam of node n's scan within kSeenBearingDeg of p's bearing (node frame) reaches
// kSeenMarginMm past p, or none returned near that bearing: the robot at p stands in free space the
// node saw.
bool layout_has_seen(const MapNode& n, const Point2& p);
// Whether the layout of `node` or of a node joined to it by an arc has seen the pose's position
// (LocalizerConfig::unseen_check).
bool map_has_seen(const Map& map, std::uint16_t node, const Pose2& pose);

class LocalPoseSearch {
 public:
  // Best grid pose of `node` (its frame) within the window around `around`, at least
  // kLocalSearchDistinctMm from it. kEmptyInput for an empty scan, kNoCandidates when no grid pose
  // scores above zero.
  Status search(const Map& map, std::uint16_t node, Span<const Point2> scan_mm, const Pose2& around,
                FinePoseEstimator& scorer, Pose2* best, std::uint32_t* best_overlap);

 private:
  LaserSearchSubsample subsample_;
};

}  // namespace hybridloc::algo
