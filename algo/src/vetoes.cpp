// The vetoes of the post-filter table (post_filter.h): steps that may mark the answer ambiguous (or
// not_localized), never change it.
#include <cmath>
#include <cstring>

#include "hybridloc/algo/local_search.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

bool veto_unmapped(StepContext&, const LocalizationResult& a, VetoFinding* f) {
  // Nothing to recognize the place by: no object, and no layout's best fit explains enough of the scan.
  f->measure = a.best_fit_inliers;
  return a.best_fit_inliers < kUnmappedMaxInlierFraction;
}

bool veto_guessed(StepContext&, const LocalizationResult& a, VetoFinding*) {
  return a.fallback == Fallback::kNothingRecognized;
}

bool veto_not_converged(StepContext&, const LocalizationResult& a, VetoFinding*) {
  return !a.converged;
}

bool veto_layout_floor(StepContext&, const LocalizationResult& a, VetoFinding* f) {
  f->measure = a.inlier_fraction;
  return a.inlier_fraction < kMinLocalizedInlierFraction;
}

bool veto_objects_elsewhere(StepContext& ctx, const LocalizationResult& a, VetoFinding* f) {
  float factors[kMaxNodes];
  unique_object_factors(ctx.map, ctx.recognition, ctx.seeds, 1.0f, factors);
  // The evidence against the answer must weigh as much as half the evidence for it.
  float answer_factor = 1.0f;
  std::uint16_t for_answer = 0;
  answer_support(ctx.map, factors, a, &answer_factor, &for_answer);
  for (const CandidateReport& c : a.candidates) {
    if (!c.candidate || c.coarse_status != Status::kOk || !(factors[c.node] > 1.0f)) continue;
    if (c.matched_points < kMinConflictMatches || 2 * c.matched_points < for_answer) continue;
    if (same_place(ctx.map, a.node, a.pose, c.node, c.coarse.planar(), kConflictMm, kConflictDeg)) continue;
    f->has_other = true;
    f->other_node = c.node;
    f->other_pose = c.coarse.planar();
    return true;
  }
  return false;
}

namespace {

// Where the robot sees `object`'s matched points and where the answer puts their map points (robot
// frame, on the floor plane): centroids, so that no lever arm of a fitted turn enters. False with fewer
// than kMinObjectPoseMatches points.
bool object_offset_mm(StepContext& ctx, const NodeRecognition& nr, std::uint16_t object,
                      const Pose2& node_in_robot, double* offset_mm) {
  const Span<const Feature> map_features = ctx.map.features();
  double seen_x = 0.0, seen_y = 0.0, map_x = 0.0, map_y = 0.0;
  std::size_t n = 0;
  for (const FeatureMatch& m : nr.matches) {
    if (m.object != object) continue;
    const Point3& p = ctx.obs.features[m.scene_feature].position_mm;
    const Point3& q = map_features[m.map_feature].position_mm;
    seen_x += p.x_mm;
    seen_y += p.y_mm;
    map_x += q.x_mm;
    map_y += q.y_mm;
    ++n;
  }
  if (n < kMinObjectPoseMatches) return false;
  const Point2 expected =
      transform(node_in_robot, Point2{static_cast<float>(map_x / n), static_cast<float>(map_y / n)});
  *offset_mm = std::hypot(seen_x / n - expected.x_mm, seen_y / n - expected.y_mm);
  return true;
}

}  // namespace

bool veto_object_misplaced(StepContext& ctx, const LocalizationResult& a, VetoFinding* f) {
  const Pose2 answer_inverse = inverse(a.pose);
  for (const NodeRecognition& nr : ctx.recognition.nodes) {
    Pose2 node_in_answer;
    if (ctx.map.relative_pose(a.node, nr.node, &node_in_answer) != Status::kOk) continue;  // cannot compare
    const Pose2 node_in_robot = compose(answer_inverse, node_in_answer);
    for (const std::uint16_t object : nr.common_objects) {
      if (ctx.map.has_twin(object)) continue;  // its points may be its twin's
      double offset_mm = 0.0;
      if (!object_offset_mm(ctx, nr, object, node_in_robot, &offset_mm)) continue;
      if (offset_mm <= kObjectMisplacedMm) continue;
      f->object = object;
      f->measure = static_cast<float>(offset_mm);
      return true;
    }
  }
  return false;
}

bool veto_only_twins(StepContext& ctx, const LocalizationResult&, VetoFinding*) {
  // Every recognized label is a twin label (each map object with it has a twin).
  if (ctx.recognition.recognized_labels.empty()) return false;
  for (const Label& l : ctx.recognition.recognized_labels) {
    for (std::size_t o = 0; o < ctx.map.object_count(); ++o) {
      if (std::strcmp(ctx.map.object(o).label.text, l.text) == 0 && !ctx.map.has_twin(o)) return false;
    }
  }
  return true;
}

bool veto_look_alike(StepContext& ctx, const LocalizationResult& a, VetoFinding* f) {
  float factors[kMaxNodes];
  const float evidence = ctx.config.object_evidence > 0.0f ? ctx.config.object_evidence : 1.0f;
  unique_object_factors(ctx.map, ctx.recognition, ctx.seeds, evidence, factors);
  // Every seed at another place than the answer (of any node, the chosen one too: a corridor whose
  // doors look alike) gets a fine pose of its own, once per place.
  ctx.places.clear();
  float answer_factor = 1.0f;
  std::uint16_t answer_matched = 0;
  answer_support(ctx.map, factors, a, &answer_factor, &answer_matched);
  float best_ratio = 0.0f;  // the best ratio over the other places checked (0: none checked)
  for (const FineSeed& seed : ctx.seeds) {
    // Objects favour the answer's place over this one: not a look-alike, whatever the laser says.
    // (A pose that did not converge still counts: a place the laser cannot rule out.)
    if (answer_factor > factors[seed.node]) continue;
    if (same_place(ctx.map, a.node, a.pose, seed.node, seed.coarse)) continue;
    bool seen = false;
    for (const FineSeed& c : ctx.places)
      seen = seen || same_place(ctx.map, c.node, c.coarse, seed.node, seed.coarse);
    if (seen) continue;
    FinePoseResult r;
    if (fine_from_seed(ctx, seed, &r) != Status::kOk) continue;
    (void)ctx.places.push_back(FineSeed{r.node, r.pose});
    (void)ctx.places.push_back(seed);
    if (same_place(ctx.map, a.node, a.pose, r.node, r.pose)) continue;  // it came back to the answer
    const float ratio = a.inlier_fraction > 0.0f ? r.inlier_fraction / a.inlier_fraction : 1.0f;
    if (ratio <= best_ratio) continue;
    best_ratio = ratio;
    if (ratio >= kLookAlikeMinRatio) {
      f->has_other = true;
      f->other_node = r.node;
      f->other_pose = r.pose;
    }
  }
  f->measure = best_ratio;
  return f->has_other;
}

bool veto_unseen(StepContext& ctx, const LocalizationResult& a, VetoFinding*) {
  return !map_has_seen(ctx.map, a.node, a.pose);
}

bool veto_runner_up(StepContext&, const LocalizationResult& a, VetoFinding* f) {
  f->measure = a.runner_up_ratio;
  return a.runner_up_ratio > kLaserOnlyMaxRunnerUpRatio;
}

}  // namespace hybridloc::algo
