// The post-filter machinery (post_filter.h): which rows are on, running them, the answer's trace.
#include "hybridloc/algo/post_filter.h"

#include <cmath>
#include <cstring>

#include "hybridloc/algo/localizer.h"

namespace hybridloc::algo {

int find_step(Span<const PostFilterStep> steps, const char* name) {
  if (name == nullptr) return -1;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (std::strcmp(steps[i].name, name) == 0) return static_cast<int>(i);
  }
  return -1;
}

bool step_on(const LocalizerConfig& config, std::size_t index) {
  if (index >= config.steps.size() || index >= kMaxPostFilterSteps) return false;
  const StepDefault d = config.steps[index].by_default;
  if (d == StepDefault::kAlways) return true;
  const bool toggled = (config.steps_toggled >> index) & 1u;
  return (d == StepDefault::kOn) != toggled;
}

bool step_on(const LocalizerConfig& config, const char* name) {
  const int i = find_step(config.steps, name);
  return i >= 0 && step_on(config, static_cast<std::size_t>(i));
}

bool set_step(LocalizerConfig* config, const char* name, bool on) {
  if (config == nullptr) return false;
  const int i = find_step(config->steps, name);
  if (i < 0 || static_cast<std::size_t>(i) >= kMaxPostFilterSteps) return false;
  const PostFilterStep& s = config->steps[static_cast<std::size_t>(i)];
  if (s.by_default == StepDefault::kAlways) return on;
  const std::uint32_t bit = 1u << i;
  const bool toggle = (s.by_default == StepDefault::kOn) != on;
  config->steps_toggled = toggle ? (config->steps_toggled | bit) : (config->steps_toggled & ~bit);
  return true;
}

namespace {

bool in_scope(const PostFilterStep& s, std::uint8_t scope, const LocalizerConfig& config,
              const LocalizationResult& answer) {
  if ((s.scope & scope) == 0) return false;
  if ((s.scope & kScopeConverged) != 0 && !answer.converged) return false;
  if ((s.scope & kScopeDefaultVariant) != 0 && config.fine.variant != FineVariant::kDefault) return false;
  return true;
}

void trace(LocalizationResult* answer, std::size_t step, StepOutcome outcome, bool has_other,
           std::uint16_t other_node, float measure) {
  StepTrace t;
  t.step = static_cast<std::uint8_t>(step);
  t.outcome = outcome;
  t.has_other = has_other;
  t.other_node = other_node;
  t.measure = measure;
  (void)answer->trace.push_back(t);  // one entry per row at most: it fits (kMaxPostFilterSteps)
}

}  // namespace

void run_refiners(StepContext& ctx, std::uint8_t scope, LocalizationResult* answer) {
  const Span<const PostFilterStep> steps = ctx.config.steps;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const PostFilterStep& s = steps[i];
    if (s.kind != StepKind::kRefiner || s.refine == nullptr || !step_on(ctx.config, i)) continue;
    if (!in_scope(s, scope, ctx.config, *answer)) continue;
    const std::uint16_t before = answer->node;
    const bool replaced = s.refine(ctx, answer);
    trace(answer, i, replaced ? StepOutcome::kReplaced : StepOutcome::kPassed, replaced, before, 0.0f);
  }
}

void run_vetoes(StepContext& ctx, std::uint8_t scope, LocalizationResult* answer) {
  const Span<const PostFilterStep> steps = ctx.config.steps;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const PostFilterStep& s = steps[i];
    if (s.kind != StepKind::kVeto || s.veto == nullptr || !step_on(ctx.config, i)) continue;
    if (!in_scope(s, scope, ctx.config, *answer)) continue;
    VetoFinding f;
    const bool fired = s.veto(ctx, *answer, &f);
    trace(answer, i, fired ? StepOutcome::kFlagged : StepOutcome::kPassed, f.has_other, f.other_node,
          f.measure);
    if (!fired) continue;
    if (answer->decided_by == nullptr) {
      answer->decided_by = &s;
      answer->ambiguity = s.reason;
      answer->answer = s.answer;
      answer->reason = s.reason_text != nullptr ? s.reason_text(*answer) : s.name;
    }
    if (f.has_other && !answer->has_other_place) {
      answer->has_other_place = true;
      answer->other_place = f.other_node;
      answer->other_pose = f.other_pose;
    }
  }
}

const StepTrace* LocalizationResult::traced(const char* name) const {
  const int i = find_step(steps, name);
  if (i < 0) return nullptr;
  for (const StepTrace& t : trace) {
    if (t.step == i) return &t;
  }
  return nullptr;
}

bool LocalizationResult::replaced_by(const char* name) const {
  const StepTrace* t = traced(name);
  return t != nullptr && t->outcome == StepOutcome::kReplaced;
}

bool LocalizationResult::flagged_by(const char* name) const {
  const StepTrace* t = traced(name);
  return t != nullptr && t->outcome == StepOutcome::kFlagged;
}

float LocalizationResult::measured_by(const char* name) const {
  const StepTrace* t = traced(name);
  return t != nullptr ? t->measure : 0.0f;
}

Status fine_from_seed(StepContext& ctx, const FineSeed& seed, FinePoseResult* out) {
  return ctx.fine.estimate(ctx.map, Span<const FineSeed>(&seed, 1), ctx.obs.scan_mm.span(), ctx.config.fine,
                           Span<ParticleSnapshot>(), out);
}

FineSeed seed_in_holder(const Map& map, const FineSeed& seed) {
  std::uint16_t holder = seed.node;
  Pose2 pose;
  if (map.node_holding(seed.node, seed.coarse, &holder, &pose) != Status::kOk) return seed;
  return FineSeed{holder, pose};
}

void take_fine_pose(const FinePoseResult& fine, LocalizationResult* answer) {
  answer->filter_node = fine.node;
  answer->handed_over = false;
  answer->node = fine.node;
  answer->pose = fine.pose;
  answer->iterations = fine.iterations;
  answer->converged = fine.converged;
  answer->confidence = fine.confidence;
  answer->node_share = fine.node_weight_share;
  answer->inlier_fraction = fine.inlier_fraction;
  answer->spread_mm = fine.spread_mm;
  answer->snapshots_written = fine.snapshots_written;
}

bool same_place(const Map& map, std::uint16_t na, const Pose2& a, std::uint16_t nb, const Pose2& b,
                double within_mm, double within_deg) {
  Pose2 b_node_in_a;
  if (map.relative_pose(na, nb, &b_node_in_a) != Status::kOk) return false;
  const Pose2 q = compose(b_node_in_a, b);
  return std::hypot(q.x_mm - a.x_mm, q.y_mm - a.y_mm) < within_mm &&
         std::fabs(wrap_angle_rad(q.theta_rad - a.theta_rad)) < within_deg * kPi / 180.0;
}

}  // namespace hybridloc::algo
