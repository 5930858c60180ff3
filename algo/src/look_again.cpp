// The second look (look_again.h): the state kept after an ambiguous answer, the samples moved by the
// odometry, Localizer::look_again, and the suggested motion.
#include "hybridloc/algo/look_again.h"

#include <cmath>

#include "hybridloc/algo/answer_covariance.h"
#include "hybridloc/algo/grid_image.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

Status validate_look(const Map& map, const Observation& obs) {
  if (map.node_count() == 0) return Status::kNoNodes;
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (obs.features.overflow_count() > 0 || obs.scan_mm.overflow_count() > 0) return Status::kCapacityExceeded;
  if (obs.scan_mm.empty()) return Status::kEmptyInput;
  for (const Point2& p : obs.scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  return Status::kOk;
}

// The motion with the odometry's noise (one draw).
Pose2 noisy_motion(const Pose2& m, Rng& rng) {
  const double d = std::hypot(m.x_mm, m.y_mm);
  const double s_xy = kLookOdomMm + d * kLookOdomPerMm;
  const double s_th = kLookOdomRad + d * kLookOdomRadPerMm + std::fabs(m.theta_rad) * kLookOdomRadPerRad;
  return Pose2{m.x_mm + rng.normal(0.0, s_xy), m.y_mm + rng.normal(0.0, s_xy),
               wrap_angle_rad(m.theta_rad + rng.normal(0.0, s_th))};
}

Particle particle_at(std::uint16_t node, const Pose2& p, float weight) {
  Particle q;
  q.x_mm = static_cast<float>(p.x_mm);
  q.y_mm = static_cast<float>(p.y_mm);
  q.theta_rad = static_cast<float>(p.theta_rad);
  q.weight = weight;
  q.node = static_cast<std::uint8_t>(node);
  return q;
}

Pose2 pose_of(const Particle& p) {
  return Pose2{p.x_mm, p.y_mm, p.theta_rad};
}

}  // namespace

const char* motion_verdict_name(MotionVerdict v) {
  switch (v) {
    case MotionVerdict::kSuggested:
      return "suggested";
    case MotionVerdict::kNoOtherPlace:
      return "no_other_place";
    case MotionVerdict::kNoFreePath:
      return "no_free_path";
    case MotionVerdict::kNewView:
      return "new_view";
  }
  return "no_other_place";
}

std::size_t Localizer::look_samples(const LocalizerConfig& config, Span<const Particle> prior,
                                    Span<Particle> scratch) {
  std::size_t n = config.fine.samples < scratch.size() ? config.fine.samples : scratch.size();
  std::size_t n_new = 0;
  if (!seeds_.empty()) {
    n_new = n - static_cast<std::size_t>(static_cast<float>(n) * (kLookSampleShare + kLookPlaceShare));
    if (n_new < seeds_.size()) n_new = seeds_.size() < n ? seeds_.size() : n;
  }
  const std::size_t n_prior = n - n_new;
  // Systematic resampling of the prior by weight.
  double total = 0.0;
  for (const Particle& p : prior) total += p.weight > 0.0f ? p.weight : 0.0f;
  Rng rng(config.fine.seed * 0x9e3779b97f4a7c15ull + 17u);
  const double u0 = rng.uniform();
  double cumulative = 0.0;
  std::size_t j = 0, k = 0;
  for (std::size_t i = 0; i < prior.size() && k < n_prior; ++i) {
    const double w = total > 0.0 ? (prior[i].weight > 0.0f ? prior[i].weight : 0.0f) / total
                                 : 1.0 / static_cast<double>(prior.size());
    cumulative += w * static_cast<double>(n_prior);
    while (k < n_prior && static_cast<double>(k) + u0 < cumulative) scratch[k++] = prior[i];
    j = i;
  }
  while (k < n_prior) scratch[k++] = prior[j];  // rounding: the last ones
  // Eq. 6 around each new seed.
  const double rho = config.fine.default_rho;
  for (std::size_t s = 0; s < n_new; ++s) {
    const FineSeed& seed = seeds_[s % seeds_.size()];
    const Pose2 p{seed.coarse.x_mm + rho * config.fine.e_x_mm * rng.normal(),
                  seed.coarse.y_mm + rho * config.fine.e_y_mm * rng.normal(),
                  wrap_angle_rad(seed.coarse.theta_rad + rho * config.fine.e_theta_rad * rng.normal())};
    scratch[k++] = particle_at(seed.node, p, 1.0f);
  }
  return k;
}

Status Localizer::look_again(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             Span<const Particle> prior, Span<const FineSeed> places, Span<Particle> scratch,
                             Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = LocalizationResult();
  out->steps = config.steps;
  seeds_.clear();
  recognition_.nodes.clear();
  recognition_.recognized_labels.clear();
  out->status = validate_look(map, obs);
  if (out->status == Status::kOk && (prior.empty() || scratch.empty())) out->status = Status::kNoCandidates;
  if (out->status != Status::kOk) return out->status;
  // The new view's recognition adds seeds of its own (none recognized: the earlier samples alone).
  if (!obs.features.empty() && recognize(map, obs, config, &recognition_) == Status::kOk) {
    const Status c = coarse(map, obs, config, recognition_, out, seeds_);
    if (c != Status::kOk && c != Status::kNoCandidates) return out->status = c;
  }
  const std::size_t n = look_samples(config, prior, scratch);
  for (const FineSeed& p : places) {
    if (seeds_.push_back(p) != Status::kOk) break;
  }
  float factors[kMaxNodes];
  Span<const float> node_factors;
  if (!recognition_.recognized_labels.empty() && config.object_evidence > 0.0f &&
      config.fine.variant == FineVariant::kDefault) {
    object_factors(map, recognition_, seeds_.span(), config.object_evidence, factors);
    node_factors = Span<const float>(factors, map.node_count());
  }
  FinePoseResult fine;
  out->status = fine_.estimate_from(map, Span<const Particle>(scratch.data(), n), obs.scan_mm.span(),
                                    config.fine, snapshots, &fine, node_factors);
  if (out->status != Status::kOk) return out->status;
  take_fine_pose(fine, out);
  // The camera saw features but no object was recognized: as in a first look (laser_guess), the
  // place is the laser's guess, never `localized` (the laser-only vetoes run too: guessed, unmapped).
  std::uint8_t scope = kScopeObjects;
  if (!obs.features.empty() && recognition_.recognized_labels.empty()) {
    out->fallback = Fallback::kNothingRecognized;
    out->best_fit_inliers = out->inlier_fraction;
    scope |= kScopeLaserOnly;
  }
  StepContext ctx = context(map, obs, config, recognition_, snapshots);
  run_refiners(ctx, kScopeObjects, out);
  run_vetoes(ctx, scope, out);
  const std::size_t written =
      out->snapshots_written < snapshots.size() ? out->snapshots_written : snapshots.size();
  const std::uint16_t sample_node = out->handed_over ? out->filter_node : out->node;
  out->covariance =
      answer_covariance(map, out->node, sample_node, written > 0 ? &snapshots[written - 1] : nullptr);
  return out->status;
}

void LookAgain::drop() {
  active_ = false;
  looks_ = 0;
  places_.clear();
  sample_count_ = 0;
  prior_count_ = 0;
}

void LookAgain::add_place(const Map& map, std::uint16_t node, const Pose2& pose) {
  if (node >= map.node_count() || !is_finite(pose)) return;
  for (const LookPlace& p : places_) {
    if (same_place(map, p.node, p.pose, node, pose)) return;
  }
  LookPlace p;
  p.node = node;
  p.pose = pose;
  (void)places_.push_back(p);
}

bool LookAgain::keep(const Map& map, const LocalizationResult& result, PlaceAnswer answer,
                     const ParticleSnapshot* samples, bool continued) {
  const std::uint8_t looks = continued ? looks_ : 0;
  drop();
  const bool unsure =
      answer == PlaceAnswer::kAmbiguous || (answer == PlaceAnswer::kLocalized && !result.converged);
  if (!unsure || looks >= kMaxLooks || result.status != Status::kOk) return false;
  looks_ = looks;
  add_place(map, result.node, result.pose);
  if (result.has_other_place) add_place(map, result.other_place, result.other_pose);
  for (const CandidateReport& c : result.candidates) {
    if (c.candidate && c.coarse_status == Status::kOk) add_place(map, c.node, c.coarse.planar());
  }
  if (samples != nullptr) {
    sample_count_ =
        samples->count < kMaxLookSamples ? samples->count : static_cast<std::uint16_t>(kMaxLookSamples);
    for (std::uint16_t i = 0; i < sample_count_; ++i) samples_[i] = samples->particles[i];
  }
  active_ = !places_.empty();
  return active_;
}

void LookAgain::move_samples(const Pose2& motion, std::uint64_t seed) {
  rng_.reseed(seed * 0x2545f4914f6cdd1dull + 3u);
  prior_count_ = 0;
  double total = 0.0;
  for (std::uint16_t i = 0; i < sample_count_; ++i)
    total += samples_[i].weight > 0.0f ? samples_[i].weight : 0.0f;
  const float place_share = sample_count_ > 0 ? kLookPlaceShare : 1.0f;
  const float sample_share = 1.0f - place_share;
  for (std::uint16_t i = 0; i < sample_count_; ++i) {
    const float w = total > 0.0 ? static_cast<float>(samples_[i].weight / total) : 1.0f / sample_count_;
    const Pose2 moved = compose(pose_of(samples_[i]), noisy_motion(motion, rng_));
    prior_[prior_count_++] = particle_at(samples_[i].node, moved, w * sample_share);
  }
  // Around each kept place: its moved pose, and the odometry's noise.
  const float per = place_share / static_cast<float>(places_.size() * kLookSamplesPerPlace);
  for (LookPlace& p : places_) {
    const Pose2 start = p.pose;
    p.pose = compose(start, motion);
    for (std::size_t k = 0; k < kLookSamplesPerPlace; ++k) {
      prior_[prior_count_++] = particle_at(p.node, compose(start, noisy_motion(motion, rng_)), per);
    }
  }
}

Status LookAgain::look(const Map& map, const Observation& obs, const LocalizerConfig& config,
                       const Pose2& motion, Localizer& localizer, Span<ParticleSnapshot> snapshots,
                       LocalizationResult* out, LookReport* report) {
  if (out == nullptr || report == nullptr) return Status::kInvalidArgument;
  *report = LookReport();
  if (!active_) return Status::kNoCandidates;
  if (!is_finite(motion) || std::hypot(motion.x_mm, motion.y_mm) > kLookMaxMotionMm) {
    drop();
    return Status::kOutOfRange;
  }
  ++looks_;
  report->look = looks_;
  report->motion = motion;
  move_samples(motion, config.fine.seed + looks_);
  StaticVector<FineSeed, kMaxLookHypotheses> moved;
  for (const LookPlace& p : places_) (void)moved.push_back(FineSeed{p.node, p.pose});
  const Status s =
      localizer.look_again(map, obs, config, Span<const Particle>(prior_, prior_count_), moved.span(),
                           Span<Particle>(scratch_, kMaxLookSamples), snapshots, out);
  if (s == Status::kOk) judge(map, *out, snapshots, report);
  return s;
}

void LookAgain::judge(const Map& map, const LocalizationResult& out, Span<const ParticleSnapshot> snapshots,
                      LookReport* report) const {
  const std::size_t written =
      out.snapshots_written < snapshots.size() ? out.snapshots_written : snapshots.size();
  const ParticleSnapshot* last = written > 0 ? &snapshots[written - 1] : nullptr;
  for (const LookPlace& p : places_) {
    LookPlace judged = p;
    double total = 0.0, at = 0.0;
    if (last != nullptr) {
      for (std::uint16_t i = 0; i < last->count; ++i) {
        const Particle& q = last->particles[i];
        total += q.weight;
        if (same_place(map, p.node, p.pose, q.node, pose_of(q))) at += q.weight;
      }
    }
    judged.share = total > 0.0 ? static_cast<float>(at / total) : 0.0f;
    const bool answer_place = same_place(map, out.node, out.pose, p.node, p.pose);
    const bool other_place =
        out.has_other_place && same_place(map, out.other_place, out.other_pose, p.node, p.pose);
    judged.ruled_out = !answer_place && !other_place && judged.share < kRuledOutShare;
    if (judged.ruled_out) ++report->ruled_out;
    (void)report->earlier.push_back(judged);
  }
}

}  // namespace hybridloc::algo
