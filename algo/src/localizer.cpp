// Localizer (localizer.h): the three stages, then the post-filter steps (post_filter.h).
#include "hybridloc/algo/localizer.h"

#include <cmath>

namespace hybridloc::algo {

namespace {

Status validate(const Map& map, const Observation& obs) {
  if (map.node_count() == 0) return Status::kNoNodes;
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (obs.features.overflow_count() > 0 || obs.scan_mm.overflow_count() > 0) return Status::kCapacityExceeded;
  if (obs.features.empty() || obs.scan_mm.empty()) return Status::kEmptyInput;
  for (const Point2& p : obs.scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  for (const Feature& f : obs.features) {
    if (!is_finite(f.position_mm)) return Status::kNonFiniteInput;
    for (float v : f.descriptor.v) {
      if (!std::isfinite(v)) return Status::kNonFiniteInput;
    }
  }
  return Status::kOk;
}

Status validate_scan(const Map& map, const Observation& obs) {
  if (map.node_count() == 0) return Status::kNoNodes;
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (obs.scan_mm.overflow_count() > 0) return Status::kCapacityExceeded;
  if (obs.scan_mm.empty()) return Status::kEmptyInput;
  for (const Point2& p : obs.scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  return Status::kOk;
}

// The answer's covariance from the final samples the caller's buffer holds (the last one written).
void set_covariance(const Map& map, Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  const std::size_t written =
      out->snapshots_written < snapshots.size() ? out->snapshots_written : snapshots.size();
  const std::uint16_t sample_node = out->handed_over ? out->filter_node : out->node;
  out->covariance =
      answer_covariance(map, out->node, sample_node, written > 0 ? &snapshots[written - 1] : nullptr);
}

// A fresh answer, made with config's table.
void start_answer(const LocalizerConfig& config, LocalizationResult* out) {
  *out = LocalizationResult();
  out->steps = config.steps;
}

// Least-squares rigid fit of the matched 3D points (eq. 3), then one trimmed refit without the
// matches whose residual exceeds limit_mm.
Result<RigidTransform> trimmed_fit(VectorRef<Point3>& from, VectorRef<Point3>& to, float limit_mm) {
  Result<RigidTransform> fit = fit_rigid(from.span(), to.span());
  if (!fit.ok()) return fit;
  std::size_t kept = 0;
  const double limit2 = static_cast<double>(limit_mm) * limit_mm;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d p(from[i].x_mm, from[i].y_mm, from[i].z_mm);
    const Eigen::Vector3d v(to[i].x_mm, to[i].y_mm, to[i].z_mm);
    const Eigen::Vector3d r = fit.value().rotation * p + fit.value().translation_mm - v;
    if (r.squaredNorm() <= limit2) {
      from[kept] = from[i];
      to[kept] = to[i];
      ++kept;
    }
  }
  if (kept < from.size() && kept >= 3) {
    (void)from.resize_down(kept);
    (void)to.resize_down(kept);
    Result<RigidTransform> refit = fit_rigid(from.span(), to.span());
    if (refit.ok()) fit = refit;
  }
  return fit;
}

}  // namespace

Status Localizer::recognize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                            RecognitionResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  HL_TRY(validate(map, obs));
  return recognizer_.recognize(map, obs, config.recognition, out);
}

Status Localizer::coarse(const Map& map, const Observation& obs, const LocalizerConfig& config,
                         const RecognitionResult& recognition, LocalizationResult* out,
                         VectorRef<FineSeed>& seeds) {
  if (out == nullptr) return Status::kInvalidArgument;
  seeds.clear();
  out->candidates.clear();
  out->recognized.clear();
  for (const Label& l : recognition.recognized_labels) (void)out->recognized.push_back(l);
  for (const NodeRecognition& nr : recognition.nodes) {
    CandidateReport* c = out->candidates.emplace_default();
    if (c == nullptr) return Status::kCapacityExceeded;
    c->node = nr.node;
    (void)c->common_objects.assign(nr.common_objects.span());
    c->has_vicinity = nr.has_vicinity;
    c->vicinity_probability = nr.vicinity_probability;
    c->candidate = nr.candidate;
    c->matched_points = static_cast<std::uint16_t>(nr.matches.size());
    if (!nr.candidate) {
      c->coarse_status = Status::kNoCandidates;
      continue;
    }
    from_.clear();
    to_.clear();
    const Span<const Feature> map_features = map.features();
    for (const FeatureMatch& m : nr.matches) {
      (void)from_.push_back(obs.features[m.scene_feature].position_mm);
      (void)to_.push_back(map_features[m.map_feature].position_mm);
    }
    const Result<RigidTransform> fit = trimmed_fit(from_, to_, config.coarse_inlier_mm);
    c->coarse_status = fit.status();
    if (!fit.ok()) continue;
    c->coarse = pose6_from_transform(fit.value());
    if (seeds.push_back(FineSeed{nr.node, c->coarse.planar()}) != Status::kOk)
      return Status::kCapacityExceeded;
  }
  if (config.seed_handoff && config.fine.variant == FineVariant::kDefault) {
    const std::size_t coarse_count = seeds.size();
    for (std::size_t i = 0; i < coarse_count && !seeds.full(); ++i) {
      const FineSeed handed = seed_in_holder(map, seeds[i]);
      if (handed.node != seeds[i].node) (void)seeds.push_back(handed);
    }
  }
  return seeds.empty() ? Status::kNoCandidates : Status::kOk;
}

Status Localizer::fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
                       Span<const FineSeed> seeds, Span<ParticleSnapshot> snapshots, LocalizationResult* out,
                       const RecognitionResult* recognition) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (seeds.empty()) return Status::kNoCandidates;
  float factors[kMaxNodes];
  Span<const float> node_factors;
  if (recognition != nullptr && config.object_evidence > 0.0f &&
      config.fine.variant == FineVariant::kDefault) {
    object_factors(map, *recognition, seeds, config.object_evidence, factors);
    node_factors = Span<const float>(factors, map.node_count());
  }
  FinePoseResult fine;
  HL_TRY(fine_.estimate(map, seeds, obs.scan_mm.span(), config.fine, snapshots, &fine, node_factors));
  take_fine_pose(fine, out);
  return Status::kOk;
}

StepContext Localizer::context(const Map& map, const Observation& obs, const LocalizerConfig& config,
                               const RecognitionResult& recognition, Span<ParticleSnapshot> snapshots) {
  return StepContext{map,       obs,   config,        recognition, seeds_.span(),
                     snapshots, fine_, local_search_, *this,       places_};
}

Status Localizer::localize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                           Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  start_answer(config, out);
  seeds_.clear();
  out->status = validate(map, obs);
  if (out->status != Status::kOk) return out->status;
  out->status = recognizer_.recognize(map, obs, config.recognition, &recognition_);
  if (out->status != Status::kOk) return out->status;
  out->status = coarse(map, obs, config, recognition_, out, seeds_);
  if (out->status != Status::kOk) return out->status;
  out->status = fine(map, obs, config, seeds_.span(), snapshots, out, &recognition_);
  if (out->status != Status::kOk) return out->status;
  StepContext ctx = context(map, obs, config, recognition_, snapshots);
  run_refiners(ctx, kScopeObjects, out);
  run_vetoes(ctx, kScopeObjects, out);
  set_covariance(map, snapshots, out);
  return out->status;
}

Status Localizer::localize_with_fallback(const Map& map, const Observation& obs,
                                         const LocalizerConfig& config, Span<ParticleSnapshot> snapshots,
                                         LocalizationResult* out, Fallback* fallback) {
  if (out == nullptr) return Status::kInvalidArgument;
  Status s = Status::kOk;
  if (obs.features.empty() && !obs.scan_mm.empty()) {
    s = laser_only(map, obs, config, snapshots, Fallback::kNoFeatures, out);
  } else {
    s = localize(map, obs, config, snapshots, out);
    if (s == Status::kNoCandidates && !obs.scan_mm.empty()) {
      // Nothing recognized: the refiners for that case (the laser's guess) may give an answer.
      StepContext ctx = context(map, obs, config, recognition_, snapshots);
      run_refiners(ctx, kScopeNoCandidates, out);
      s = out->status;
    }
  }
  if (fallback != nullptr) *fallback = out->fallback;
  return s;
}

Status Localizer::localize_laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                      Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  return laser_only(map, obs, config, snapshots, Fallback::kNone, out);
}

Status Localizer::laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             Span<ParticleSnapshot> snapshots, Fallback why, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  start_answer(config, out);
  out->laser_only = true;
  out->fallback = why;
  seeds_.clear();
  out->status = validate_scan(map, obs);
  if (out->status != Status::kOk) return out->status;
  out->status = laser_search_.search(map, obs.scan_mm.span(), config.laser_search, fine_, laser_seeds_);
  if (out->status != Status::kOk) return out->status;
  for (const LaserSearchSeed& s : laser_seeds_) (void)seeds_.push_back(s.seed);
  for (std::size_t node = 0; node < map.node_count(); ++node) {
    if (laser_search_.node_best(node) == 0) continue;
    CandidateReport* c = out->candidates.emplace_default();
    if (c == nullptr) break;
    c->node = static_cast<std::uint16_t>(node);
    c->candidate = true;
    c->coarse_status = Status::kOk;
    for (const LaserSearchSeed& s : laser_seeds_) {
      if (s.seed.node != node) continue;
      c->coarse = Pose6{s.seed.coarse.x_mm, s.seed.coarse.y_mm, 0.0, 0.0, 0.0, s.seed.coarse.theta_rad};
      break;
    }
  }
  out->status = fine(map, obs, config, seeds_.span(), snapshots, out);
  if (out->status != Status::kOk) return out->status;
  // The laser alone recognizes nothing: the steps see an empty recognition.
  recognition_.nodes.clear();
  recognition_.recognized_labels.clear();
  StepContext ctx = context(map, obs, config, recognition_, snapshots);
  run_refiners(ctx, kScopeLaserOnly, out);
  measure_laser_only(ctx, out);
  run_vetoes(ctx, kScopeLaserOnly, out);
  set_covariance(map, snapshots, out);
  return out->status;
}

void Localizer::measure_laser_only(StepContext& ctx, LocalizationResult* out) {
  const Map& map = ctx.map;
  out->best_fit_inliers = out->inlier_fraction;
  if (!out->converged) {
    const LaserSearchSeed* top = nullptr;
    for (const LaserSearchSeed& s : laser_seeds_) {
      if (top == nullptr || s.overlap > top->overlap) top = &s;
    }
    FinePoseResult r;
    if (top != nullptr && fine_from_seed(ctx, top->seed, &r) == Status::kOk &&
        r.inlier_fraction > out->best_fit_inliers) {
      out->best_fit_inliers = r.inlier_fraction;
    }
  }
  // The runner-up: the best seed at another place than the answer, of any node (the answer's too: a
  // room that looks the same turned around), against the best seed at the answer's place.
  std::uint32_t chosen = 0, runner_up = 0;
  for (const LaserSearchSeed& s : laser_seeds_) {
    if (same_place(map, out->node, out->pose, s.seed.node, s.seed.coarse)) {
      if (s.overlap > chosen) chosen = s.overlap;
    } else if (s.overlap > runner_up) {
      runner_up = s.overlap;
    }
  }
  if (chosen == 0) chosen = laser_search_.node_best(out->node);
  out->runner_up_ratio = chosen > 0 ? static_cast<float>(runner_up) / static_cast<float>(chosen) : 1.0f;
}

}  // namespace hybridloc::algo
