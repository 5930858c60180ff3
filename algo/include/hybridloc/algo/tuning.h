// Every tuning threshold of the localizer in one place, by stage, each with its unit and the data it was
// set on (docs/decisions.md and docs/fine_pose.md give the measurements). Capacities (how much fits) are
// in config.h; the paper's parameters and the switches a user sets are in the stages' config structs.
// Reason strings that cite a threshold format it from here (post_filter.cpp), never retype it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::algo {

// ---- Stage 3, the fine pose (fine_pose.cpp) --------------------------------------------------------

// Seeds farther than this from their node are refused (keeps every cell computation in range), mm.
inline constexpr double kMaxSeedOffsetMm = 1.0e6;
// Robot points farther than this from the robot are dropped (no laser reaches them), mm.
inline constexpr float kMaxRobotRangeMm = 1.0e5f;
// kDefault likelihood kernel (truncated quadratic, mm): its radius shrinks with the sample spread.
// Set on the rendered home and the CARMEN logs (docs/fine_pose.md).
inline constexpr float kKernelMaxMm = 300.0f;
inline constexpr float kKernelMinMm = 40.0f;
inline constexpr float kKernelPerSpread = 2.0f;   // kernel radius = this x sample spread (eq. 11 measure)
inline constexpr float kCoarseKernelMm = 150.0f;  // above it, the filter scores half of its points
static_assert(kKernelMinMm < kCoarseKernelMm && kCoarseKernelMm < kKernelMaxMm,
              "kernel schedule out of order");
// kDefault annealed proposal: noise = this x the node's weighted sample std, within [floor, B].
inline constexpr float kProposalPerStd = 0.7f;
inline constexpr float kProposalFloorMm = 5.0f;
inline constexpr float kProposalFloorRad = 0.002f;
// kDefault stops (not converged) when the eq. 11 spread has not shrunk below kStallShrink x its best
// value for kStallIterations iterations.
inline constexpr double kStallShrink = 0.95;
inline constexpr std::uint16_t kStallIterations = 8;
static_assert(kStallShrink > 0.0 && kStallShrink < 1.0, "a stall must be a failure to shrink");
// kDefault estimate: weighted mean of the chosen node's samples around its heaviest sample (mm, rad).
inline constexpr double kModeRadiusMm = 100.0;
inline constexpr double kModeRadiusRad = 5.0 * kPi / 180.0;
// kDefault refinement: inlier radius schedule (mm) and stopping rule (mm, rad per step).
inline constexpr float kRefineInlierMinMm = 50.0f;
inline constexpr float kRefineInlierDecay = 0.7f;
inline constexpr double kRefineStopMm = 0.05;
inline constexpr double kRefineStopRad = 1.0e-5;
inline constexpr double kRefineMaxStepMm = 100.0;
inline constexpr double kRefineMaxStepRad = 0.05;
static_assert(kRefineInlierDecay > 0.0f && kRefineInlierDecay < 1.0f, "the inlier radius must shrink");
// Robot points within this distance of the node's layout count as inliers (confidence, every
// inlier_fraction the post-filter steps compare), mm.
inline constexpr float kConfidenceInlierMm = 50.0f;

// ---- The laser alone (laser_search.cpp, local_search.cpp) -----------------------------------------

inline constexpr float kLaserSearchRadiusMm = 3000.0f;     // area searched around a node without a region
inline constexpr std::size_t kLaserSearchScanPoints = 90;  // scan points scored per pose (a subsample)
inline constexpr std::size_t kLaserSearchMaxPosesPerNode = 400000;  // grid points x headings, per node

// local_search: runs when the answer's layout explains less than this share of the scan points
// (every wrong place of the generated worlds' experiment 3 was below 0.55; docs/decisions.md).
inline constexpr float kLocalSearchBelowInliers = 0.6f;
inline constexpr float kLocalSearchRadiusMm = 1200.0f;  // window half-width in x and y
inline constexpr float kLocalSearchStepMm = 100.0f;
inline constexpr float kLocalSearchHalfTurnDeg = 12.0f;  // window half-width in heading
inline constexpr float kLocalSearchStepDeg = 3.0f;
inline constexpr float kLocalSearchDistinctMm = 300.0f;  // an alternative lies at least this far away
// The alternative replaces the answer when its fine pose explains this much more of the scan.
inline constexpr float kLocalSearchMinGain = 0.05f;
static_assert(kLocalSearchDistinctMm < kLocalSearchRadiusMm,
              "the window must reach past the distinct radius");

// unseen: the beams of a layout within this bearing of the answer's position must reach this far past
// it (the robot's body stands in free space); set behind the sofas of the generated apartments.
inline constexpr double kSeenBearingDeg = 2.0;
inline constexpr double kSeenMarginMm = 200.0;

// ---- After the filter (post_filter.h) --------------------------------------------------------------

// Two poses are one place of the map within this distance and turn through the map's arcs.
inline constexpr double kSamePlaceMm = 500.0;
inline constexpr double kSamePlaceDeg = 10.0;

// region_handoff: the holder's own fine pose may refine the handed-over pose by this much; farther,
// its layout pulls the pose to another place and the converged pose is carried over instead.
inline constexpr double kHandoverMaxShiftMm = 200.0;
inline constexpr double kHandoverMaxShiftDeg = 5.0;

// conflict (and object_choice): a coarse pose from fewer matched points is too weak to contradict the
// answer; coarse poses are rough, so only one this far from the answer contradicts it.
inline constexpr std::uint16_t kMinConflictMatches = 20;
inline constexpr double kConflictMm = 1500.0;
inline constexpr double kConflictDeg = 45.0;
static_assert(kConflictMm > kSamePlaceMm && kConflictDeg > kSamePlaceDeg,
              "a conflicting place must lie beyond one place");
// object_pose: an object counts with this many matched points (fewer: a false recognition of 9 to 15
// points in the rendered home was seen 6.4 m off), and is misplaced this far off (mm).
inline constexpr std::uint16_t kMinObjectPoseMatches = 20;
inline constexpr double kObjectMisplacedMm = 1000.0;

// look_alike (and object_choice): the other place's inlier fraction over the chosen one's, at least this.
inline constexpr float kLookAlikeMinRatio = 0.9f;

// layout_floor: `localized` only when the answer's layout explains at least this fraction of the scan
// points at the pose (inlier_fraction). Below it, most of what the lasers see is not in the map there
// (docs/decisions.md: measured on 7 worlds, it removed 6 of 7 wrong places and 2.5 % of the right
// answers).
inline constexpr float kMinLocalizedInlierFraction = 0.4f;
static_assert(kMinLocalizedInlierFraction < kLocalSearchBelowInliers,
              "the local search must look at every answer near the floor");

// runner_up (laser only): `localized` only when the runner-up place's best layout overlap is under
// this share of the chosen place's.
inline constexpr float kLaserOnlyMaxRunnerUpRatio = 0.9f;

// unmapped (laser only: the camera down, or no object recognized): `not_localized` when the best fit of
// any layout (best_fit_inliers) explains less than this fraction of the scan. Measured
// (docs/decisions.md): the laser-only answers at mapped places of the 20 generated worlds explained at
// least 0.38 of the scan (78 answers), a round room not in the map 0.10.
inline constexpr float kUnmappedMaxInlierFraction = 0.25f;
static_assert(kUnmappedMaxInlierFraction < kMinLocalizedInlierFraction,
              "an unmapped place explains less than a localized one");

}  // namespace hybridloc::algo
