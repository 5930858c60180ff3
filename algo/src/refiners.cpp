// The refiners of the post-filter table (post_filter.h): steps that may replace the answer.
#include <cmath>

#include "hybridloc/algo/local_search.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

// The samples the caller keeps (the firmware's covariance, the figures) must be those of the pose that
// replaced the filter's: the same single-seed run again (same seed, same result) into the buffer.
std::uint16_t snapshots_of(StepContext& ctx, const FineSeed& seed) {
  if (ctx.snapshots.empty()) return 0;
  FinePoseResult again;
  if (ctx.fine.estimate(ctx.map, Span<const FineSeed>(&seed, 1), ctx.obs.scan_mm.span(), ctx.config.fine,
                        ctx.snapshots, &again) != Status::kOk) {
    return 0;
  }
  return again.snapshots_written;
}

}  // namespace

bool hand_over_region(StepContext& ctx, LocalizationResult* a) {
  // The samples converged into a node whose layout fits, but the pose may lie in the area another
  // node stands for (open-plan rooms): refine it in that node.
  std::uint16_t holder = a->node;
  Pose2 in_holder;
  if (ctx.map.node_holding(a->node, a->pose, &holder, &in_holder) != Status::kOk || holder == a->node)
    return false;
  FinePoseResult refined;
  if (fine_from_seed(ctx, FineSeed{holder, in_holder}, &refined) != Status::kOk || refined.node != holder)
    return false;
  const bool moved = std::hypot(refined.pose.x_mm - in_holder.x_mm, refined.pose.y_mm - in_holder.y_mm) >
                         kHandoverMaxShiftMm ||
                     std::fabs(wrap_angle_rad(refined.pose.theta_rad - in_holder.theta_rad)) >
                         kHandoverMaxShiftDeg * kPi / 180.0;
  if (a->converged && (!refined.converged || moved)) {
    // The place was found; the holder's layout alone cannot pin the pose down (it sees little of
    // where the robot stands), or pulls it to another place (one face of a sofa seen from each
    // side): the converged pose, carried into the holder's frame.
    refined.pose = in_holder;
    refined.converged = true;
    refined.confidence = a->confidence;
    refined.inlier_fraction = a->inlier_fraction;
    refined.node_weight_share = a->node_share;
    refined.spread_mm = a->spread_mm;
  }
  // Both layouts describe this place: the scan is as well explained as the better of them says.
  if (a->converged && a->inlier_fraction > refined.inlier_fraction) {
    refined.inlier_fraction = a->inlier_fraction;
    refined.confidence = a->confidence;
  }
  const std::uint16_t filter_node = a->filter_node;
  refined.iterations = static_cast<std::uint16_t>(refined.iterations + a->iterations);
  refined.snapshots_written = a->snapshots_written;
  take_fine_pose(refined, a);
  a->filter_node = filter_node;
  a->handed_over = true;
  return true;
}

bool choose_by_objects(StepContext& ctx, LocalizationResult* a) {
  float factors[kMaxNodes];
  unique_object_factors(ctx.map, ctx.recognition, ctx.seeds, 1.0f, factors);
  float answer_factor = 1.0f;
  std::uint16_t answer_matched = 0;
  answer_support(ctx.map, factors, *a, &answer_factor, &answer_matched);
  // The scan share the answer explains at its pose (unconverged: the mean pose of its heaviest node).
  const float answer_inliers = a->inlier_fraction;
  float best_factor = answer_factor;
  float best_inliers = 0.0f;
  FinePoseResult best;
  FineSeed best_seed;
  bool found = false;
  for (const CandidateReport& c : a->candidates) {
    if (!c.candidate || c.coarse_status != Status::kOk || !(factors[c.node] > answer_factor)) continue;
    if (c.matched_points < kMinConflictMatches || 2 * c.matched_points < answer_matched) continue;
    if (a->converged && same_place(ctx.map, a->node, a->pose, c.node, c.coarse.planar())) continue;
    // Seeded in the node whose area holds the coarse pose (an object seen through a door puts the robot
    // in the room behind it, whose layout is where its scan is).
    const FineSeed coarse_seed{c.node, c.coarse.planar()};
    const FineSeed seed = ctx.config.seed_handoff ? seed_in_holder(ctx.map, coarse_seed) : coarse_seed;
    FinePoseResult r;
    if (fine_from_seed(ctx, seed, &r) != Status::kOk || !r.converged) continue;
    if (a->converged && same_place(ctx.map, a->node, a->pose, r.node, r.pose)) continue;  // came back
    // The layout there must explain the scan about as well as the answer's does: the objects choose
    // between places the laser cannot tell apart, never against the laser.
    if (r.inlier_fraction < kLookAlikeMinRatio * answer_inliers) continue;
    if (factors[c.node] < best_factor ||
        (factors[c.node] == best_factor && r.inlier_fraction <= best_inliers))
      continue;
    best_factor = factors[c.node];
    best_inliers = r.inlier_fraction;
    best = r;
    best_seed = seed;
    found = true;
  }
  if (!found) return false;
  best.snapshots_written = snapshots_of(ctx, best_seed);
  const std::uint16_t filter_iterations = a->iterations;
  take_fine_pose(best, a);
  if (step_on(ctx.config, "region_handoff")) (void)hand_over_region(ctx, a);
  a->iterations = static_cast<std::uint16_t>(a->iterations + filter_iterations);
  return true;
}

bool search_locally(StepContext& ctx, LocalizationResult* a) {
  if (a->inlier_fraction >= kLocalSearchBelowInliers) return false;
  // An optional look: whatever fails in it, the filter's answer stands.
  Pose2 best;
  std::uint32_t overlap = 0;
  if (ctx.local_search.search(ctx.map, a->node, ctx.obs.scan_mm.span(), a->pose, ctx.fine, &best, &overlap) !=
      Status::kOk) {
    return false;
  }
  const FineSeed seed{a->node, best};
  FinePoseResult alt;
  const Status e = fine_from_seed(ctx, seed, &alt);
  if (e != Status::kOk && e != Status::kNotConverged) return false;
  a->iterations = static_cast<std::uint16_t>(a->iterations + alt.iterations);
  if (!alt.converged || alt.node != a->node || alt.inlier_fraction < a->inlier_fraction + kLocalSearchMinGain)
    return false;
  a->snapshots_written = snapshots_of(ctx, seed);
  a->handed_over = false;  // the samples are in the answer's node now
  a->filter_node = a->node;
  a->pose = alt.pose;
  a->confidence = alt.confidence;
  a->node_share = alt.node_weight_share;
  a->inlier_fraction = alt.inlier_fraction;
  a->spread_mm = alt.spread_mm;
  return true;
}

bool guess_by_laser(StepContext& ctx, LocalizationResult* a) {
  // Features were seen but nothing recognized: the laser's best guess over every node (never more than
  // ambiguous: the `guessed` veto).
  (void)ctx.localizer.laser_only(ctx.map, ctx.obs, ctx.config, ctx.snapshots, Fallback::kNothingRecognized,
                                 a);
  return true;
}

}  // namespace hybridloc::algo
