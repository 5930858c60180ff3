#include "hybridloc/algo/localizer.h"

#include <cmath>
#include <cstring>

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

bool is_seed_node(Span<const FineSeed> seeds, std::uint16_t node) {
  for (const FineSeed& s : seeds) {
    if (s.node == node) return true;
  }
  return false;
}

// Whether another candidate node than `self` has an object labelled `label` in common with the scene.
bool shared_with_another_candidate(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds,
                                   std::uint16_t self, const char* label) {
  for (const NodeRecognition& other : rec.nodes) {
    if (other.node == self || !is_seed_node(seeds, other.node)) continue;
    for (std::uint16_t o : other.common_objects) {
      if (std::strcmp(map.object(o).label.text, label) == 0) return true;
    }
  }
  return false;
}

}  // namespace

void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors) {
  for (std::size_t k = 0; k < kMaxNodes; ++k) factors[k] = 1.0f;
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    int unique = 0;
    for (std::uint16_t o : nr.common_objects) {
      if (!shared_with_another_candidate(map, rec, seeds, nr.node, map.object(o).label.text)) ++unique;
    }
    factors[nr.node] = std::exp(evidence * static_cast<float>(unique));
  }
}

namespace {

void reset(LocalizationResult* out) {
  out->status = Status::kOk;
  out->node = 0;
  out->pose = Pose2{};
  out->candidates.clear();
  out->recognized.clear();
  out->iterations = 0;
  out->converged = false;
  out->confidence = 0.0f;
  out->node_share = 0.0f;
  out->inlier_fraction = 0.0f;
  out->spread_mm = 0.0f;
  out->snapshots_written = 0;
  out->handed_over = false;
  out->filter_node = 0;
  out->laser_only = false;
  out->runner_up_ratio = 0.0f;
}

}  // namespace

Status Localizer::recognize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                            RecognitionResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  HL_TRY(validate(map, obs));
  return recognizer_.recognize(map, obs, config.recognition, out);
}

Status Localizer::coarse(const Map& map, const Observation& obs, const LocalizerConfig& config,
                         const RecognitionResult& recognition, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  seeds_.clear();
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
    // Least-squares rigid fit of the matched 3D points (eq. 3), then one trimmed
    // refit without the matches whose residual exceeds coarse_inlier_mm.
    from_.clear();
    to_.clear();
    const Span<const Feature> map_features = map.features();
    for (const FeatureMatch& m : nr.matches) {
      (void)from_.push_back(obs.features[m.scene_feature].position_mm);
      (void)to_.push_back(map_features[m.map_feature].position_mm);
    }
    Result<RigidTransform> fit = fit_rigid(from_.span(), to_.span());
    if (fit.ok()) {
      std::size_t kept = 0;
      const double limit2 = static_cast<double>(config.coarse_inlier_mm) * config.coarse_inlier_mm;
      for (std::size_t i = 0; i < from_.size(); ++i) {
        const Eigen::Vector3d p(from_[i].x_mm, from_[i].y_mm, from_[i].z_mm);
        const Eigen::Vector3d v(to_[i].x_mm, to_[i].y_mm, to_[i].z_mm);
        const Eigen::Vector3d r = fit.value().rotation * p + fit.value().translation_mm - v;
        if (r.squaredNorm() <= limit2) {
          from_[kept] = from_[i];
          to_[kept] = to_[i];
          ++kept;
        }
      }
      if (kept < from_.size() && kept >= 3) {
        (void)from_.resize_down(kept);
        (void)to_.resize_down(kept);
        Result<RigidTransform> refit = fit_rigid(from_.span(), to_.span());
        if (refit.ok()) fit = refit;
      }
    }
    c->coarse_status = fit.status();
    if (!fit.ok()) continue;
    c->coarse = pose6_from_transform(fit.value());
    if (seeds_.push_back(FineSeed{nr.node, c->coarse.planar()}) != Status::kOk)
      return Status::kCapacityExceeded;
  }
  return seeds_.empty() ? Status::kNoCandidates : Status::kOk;
}

Status Localizer::fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
                       Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (seeds_.empty()) return Status::kNoCandidates;
  FinePoseResult fine;
  HL_TRY(fine_.estimate(map, seeds_.span(), obs.scan_mm.span(), config.fine, snapshots, &fine));
  out->filter_node = fine.node;
  out->handed_over = false;
  if (config.region_handoff) {
    // The samples converged into a node whose layout fits, but the pose may lie in
    // the area another node stands for (open-plan rooms): refine it in that node.
    std::uint16_t holder = fine.node;
    Pose2 in_holder;
    if (map.node_holding(fine.node, fine.pose, &holder, &in_holder) == Status::kOk && holder != fine.node) {
      const FineSeed seed{holder, in_holder};
      FinePoseResult refined;
      if (fine_.estimate(map, Span<const FineSeed>(&seed, 1), obs.scan_mm.span(), config.fine,
                         Span<ParticleSnapshot>(), &refined) == Status::kOk &&
          refined.node == holder) {
        refined.iterations = static_cast<std::uint16_t>(refined.iterations + fine.iterations);
        refined.snapshots_written = fine.snapshots_written;
        fine = refined;
        out->handed_over = true;
      }
    }
  }
  out->node = fine.node;
  out->pose = fine.pose;
  out->iterations = fine.iterations;
  out->converged = fine.converged;
  out->confidence = fine.confidence;
  out->node_share = fine.node_weight_share;
  out->inlier_fraction = fine.inlier_fraction;
  out->spread_mm = fine.spread_mm;
  out->snapshots_written = fine.snapshots_written;
  return Status::kOk;
}

Status Localizer::localize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                           Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  reset(out);
  seeds_.clear();
  out->status = validate(map, obs);
  if (out->status != Status::kOk) return out->status;
  out->status = recognizer_.recognize(map, obs, config.recognition, &recognition_);
  if (out->status != Status::kOk) return out->status;
  out->status = coarse(map, obs, config, recognition_, out);
  if (out->status != Status::kOk) return out->status;
  if (config.object_evidence > 0.0f && config.fine.variant == FineVariant::kDefault) {
    float factors[kMaxNodes];
    object_factors(map, recognition_, seeds_.span(), config.object_evidence, factors);
    (void)fine_.set_node_factors(Span<const float>(factors, map.node_count()));
  }
  out->status = fine(map, obs, config, snapshots, out);
  return out->status;
}

Status Localizer::localize_with_fallback(const Map& map, const Observation& obs,
                                         const LocalizerConfig& config, Span<ParticleSnapshot> snapshots,
                                         LocalizationResult* out, Fallback* fallback) {
  Fallback f = Fallback::kNone;
  Status s = Status::kOk;
  if (obs.features.empty() && !obs.scan_mm.empty()) {
    f = Fallback::kNoFeatures;
  } else {
    s = localize(map, obs, config, snapshots, out);
  }
  if (f != Fallback::kNone) s = localize_laser_only(map, obs, config, snapshots, out);
  if (fallback != nullptr) *fallback = f;
  return s;
}

Status Localizer::localize_laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                      Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  reset(out);
  out->laser_only = true;
  seeds_.clear();
  if (map.node_count() == 0) return out->status = Status::kNoNodes;
  if (!map.finalized()) return out->status = Status::kMapNotFinalized;
  if (obs.scan_mm.overflow_count() > 0) return out->status = Status::kCapacityExceeded;
  if (obs.scan_mm.empty()) return out->status = Status::kEmptyInput;
  for (const Point2& p : obs.scan_mm) {
    if (!is_finite(p)) return out->status = Status::kNonFiniteInput;
  }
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
  out->status = fine(map, obs, config, snapshots, out);
  if (out->status != Status::kOk) return out->status;
  const std::uint32_t chosen = laser_search_.node_best(out->node);
  std::uint32_t runner_up = 0;
  for (std::size_t node = 0; node < map.node_count(); ++node) {
    if (node != out->node && laser_search_.node_best(node) > runner_up)
      runner_up = laser_search_.node_best(node);
  }
  out->runner_up_ratio = chosen > 0 ? static_cast<float>(runner_up) / static_cast<float>(chosen) : 1.0f;
  return out->status;
}

}  // namespace hybridloc::algo
