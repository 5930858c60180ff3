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

// The seed in the node whose area holds its pose (seed_handoff); the seed itself when no area holds it.
FineSeed seed_in_holder(const Map& map, const FineSeed& seed) {
  std::uint16_t holder = seed.node;
  Pose2 pose;
  if (map.node_holding(seed.node, seed.coarse, &holder, &pose) != Status::kOk) return seed;
  return FineSeed{holder, pose};
}

bool is_seed_node(Span<const FineSeed> seeds, std::uint16_t node) {
  for (const FineSeed& s : seeds) {
    if (s.node == node) return true;
  }
  return false;
}

}  // namespace

void unique_object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds,
                           float evidence, float* factors) {
  for (std::size_t k = 0; k < kMaxNodes; ++k) factors[k] = 1.0f;
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    int unique = 0;
    for (std::uint16_t o : nr.common_objects) {
      // A twin (the same label at another place of the map, candidate or not) is no evidence for one place.
      // Without one, the label is one object at one place, whichever nodes saw it: evidence for that place.
      if (!map.has_twin(o)) ++unique;
    }
    factors[nr.node] = std::exp(evidence * static_cast<float>(unique));
  }
}

void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors) {
  for (std::size_t k = 0; k < kMaxNodes; ++k) factors[k] = 1.0f;
  // u(N): how many of the recognized labels node N holds. A label held by several places (a twin, or
  // one object seen from two node points) raises each of them alike: evidence for all, never for one.
  int held[kMaxNodes] = {};  // a seed node without a recognition entry holds none
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    int labels = 0;
    for (std::size_t i = 0; i < nr.common_objects.size(); ++i) {
      const char* label = map.object(nr.common_objects[i]).label.text;
      bool again = false;  // the node holds two objects with this label: count the label once
      for (std::size_t j = 0; j < i && !again; ++j)
        again = std::strcmp(map.object(nr.common_objects[j]).label.text, label) == 0;
      labels += again ? 0 : 1;
    }
    held[nr.node] = labels;
  }
  int fewest = -1;
  for (const FineSeed& sd : seeds) {
    if (fewest < 0 || held[sd.node] < fewest) fewest = held[sd.node];
  }
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    factors[nr.node] = std::exp(evidence * static_cast<float>(held[nr.node] - fewest));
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
  out->moved_locally = false;
  out->chosen_by_objects = false;
  out->objects_overruled_node = 0;
  out->unseen = false;
  out->filter_node = 0;
  out->laser_only = false;
  out->runner_up_ratio = 0.0f;
  out->best_fit_inliers = 0.0f;
  out->nothing_recognized = false;
  out->look_alike = false;
  out->look_alike_node = 0;
  out->look_alike_pose = Pose2{};
  out->look_alike_ratio = 0.0f;
  out->only_twins = false;
  out->objects_elsewhere = false;
  out->objects_elsewhere_node = 0;
  out->object_disagrees = false;
  out->disagreeing_object = 0;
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
  if (config.seed_handoff && config.fine.variant == FineVariant::kDefault) {
    const std::size_t coarse_count = seeds_.size();
    for (std::size_t i = 0; i < coarse_count && !seeds_.full(); ++i) {
      const FineSeed handed = seed_in_holder(map, seeds_[i]);
      if (handed.node != seeds_[i].node) (void)seeds_.push_back(handed);
    }
  }
  return seeds_.empty() ? Status::kNoCandidates : Status::kOk;
}

Status Localizer::fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
                       Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (seeds_.empty()) return Status::kNoCandidates;
  FinePoseResult fine;
  HL_TRY(fine_.estimate(map, seeds_.span(), obs.scan_mm.span(), config.fine, snapshots, &fine));
  settle(map, obs, config, fine, out);
  return Status::kOk;
}

void Localizer::settle(const Map& map, const Observation& obs, const LocalizerConfig& config,
                       FinePoseResult fine, LocalizationResult* out) {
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
        const bool moved = std::hypot(refined.pose.x_mm - in_holder.x_mm,
                                      refined.pose.y_mm - in_holder.y_mm) > kHandoverMaxShiftMm ||
                           std::fabs(wrap_angle_rad(refined.pose.theta_rad - in_holder.theta_rad)) >
                               kHandoverMaxShiftDeg * kPi / 180.0;
        if (fine.converged && (!refined.converged || moved)) {
          // The place was found; the holder's layout alone cannot pin the pose down (it sees
          // little of where the robot stands), or pulls it to another place (one face of a sofa
          // seen from each side): the converged pose, carried into the holder's frame.
          refined.pose = in_holder;
          refined.converged = true;
          refined.confidence = fine.confidence;
          refined.inlier_fraction = fine.inlier_fraction;
          refined.node_weight_share = fine.node_weight_share;
          refined.spread_mm = fine.spread_mm;
        }
        // Both layouts describe this place: the scan is as well explained as the better of them says.
        if (fine.converged && fine.inlier_fraction > refined.inlier_fraction) {
          refined.inlier_fraction = fine.inlier_fraction;
          refined.confidence = fine.confidence;
        }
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
}

void Localizer::set_object_factors(const Map& map, const LocalizerConfig& config) {
  if (config.object_evidence > 0.0f && config.fine.variant == FineVariant::kDefault) {
    float factors[kMaxNodes];
    object_factors(map, recognition_, seeds_.span(), config.object_evidence, factors);
    (void)fine_.set_node_factors(Span<const float>(factors, map.node_count()));
  }
}

namespace {

// Whether every recognized label is a twin label (each map object with it has a twin).
bool only_twins_recognized(const Map& map, const RecognitionResult& rec) {
  if (rec.recognized_labels.empty()) return false;
  for (const Label& l : rec.recognized_labels) {
    for (std::size_t o = 0; o < map.object_count(); ++o) {
      if (std::strcmp(map.object(o).label.text, l.text) == 0 && !map.has_twin(o)) return false;
    }
  }
  return true;
}

// Whether pose a (in node na's frame) and pose b (in node nb's frame) are one place of the map:
// within 500 mm and 10 deg through the map's arcs. Unrelated nodes are never one place.
bool same_place(const Map& map, std::uint16_t na, const Pose2& a, std::uint16_t nb, const Pose2& b,
                double within_mm = 500.0, double within_deg = 10.0) {
  Pose2 b_node_in_a;
  if (map.relative_pose(na, nb, &b_node_in_a) != Status::kOk) return false;
  const Pose2 q = compose(b_node_in_a, b);
  return std::hypot(q.x_mm - a.x_mm, q.y_mm - a.y_mm) < within_mm &&
         std::fabs(wrap_angle_rad(q.theta_rad - a.theta_rad)) < within_deg * kPi / 180.0;
}

// What speaks for the answer's place: the largest object factor and matched-point count over the
// candidates that are the answer's node, the node its samples converged in (before a hand-over), or
// whose coarse pose lies at the answer's place.
void answer_support(const Map& map, const float* factors, const LocalizationResult& out, float* factor,
                    std::uint16_t* matched) {
  *factor = factors[out.node];
  *matched = 0;
  for (const CandidateReport& c : out.candidates) {
    const bool here =
        c.node == out.node || c.node == out.filter_node ||
        (c.coarse_status == Status::kOk &&
         same_place(map, out.node, out.pose, c.node, c.coarse.planar(), kConflictMm, kConflictDeg));
    if (!here) continue;
    if (factors[c.node] > *factor) *factor = factors[c.node];
    if (c.matched_points > *matched) *matched = c.matched_points;
  }
}

}  // namespace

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
  set_object_factors(map, config);
  out->status = fine(map, obs, config, snapshots, out);
  if (out->status == Status::kOk && config.object_choice && config.fine.variant == FineVariant::kDefault) {
    choose_by_objects(map, obs, config, snapshots, out);
  }
  if (out->status != Status::kOk || !out->converged || config.fine.variant != FineVariant::kDefault) {
    return out->status;
  }
  if (config.local_search && out->inlier_fraction < kLocalSearchBelowInliers) {
    out->status = research_locally(map, obs, config, snapshots, out);
    if (out->status != Status::kOk) return out->status;
  }
  if (config.twin_check) out->only_twins = only_twins_recognized(map, recognition_);
  if (config.conflict_check) check_conflicts(map, out);
  if (config.object_pose_check) check_object_poses(map, obs, out);
  if (config.look_alike_check) out->status = check_look_alikes(map, obs, config, out);
  if (config.unseen_check) out->unseen = !map_has_seen(map, out->node, out->pose);
  return out->status;
}

std::uint16_t Localizer::snapshots_of(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                      const FineSeed& seed, Span<ParticleSnapshot> snapshots) {
  // The samples the caller keeps (the firmware's covariance, the figures) must be those of the pose
  // that replaced the filter's: the same single-seed run again (same seed, same result) into the buffer.
  if (snapshots.empty()) return 0;
  FinePoseResult again;
  if (fine_.estimate(map, Span<const FineSeed>(&seed, 1), obs.scan_mm.span(), config.fine, snapshots,
                     &again) != Status::kOk) {
    return 0;
  }
  return again.snapshots_written;
}

Status Localizer::research_locally(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                   Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  // An optional look: whatever fails in it, the filter's answer stands.
  Pose2 best;
  std::uint32_t overlap = 0;
  if (local_search_.search(map, out->node, obs.scan_mm.span(), out->pose, fine_, &best, &overlap) !=
      Status::kOk) {
    return Status::kOk;
  }
  const FineSeed seed{out->node, best};
  FinePoseResult alt;
  const Status e = fine_.estimate(map, Span<const FineSeed>(&seed, 1), obs.scan_mm.span(), config.fine,
                                  Span<ParticleSnapshot>(), &alt);
  if (e != Status::kOk && e != Status::kNotConverged) return Status::kOk;
  out->iterations = static_cast<std::uint16_t>(out->iterations + alt.iterations);
  if (!alt.converged || alt.node != out->node ||
      alt.inlier_fraction < out->inlier_fraction + kLocalSearchMinGain) {
    return Status::kOk;
  }
  out->snapshots_written = snapshots_of(map, obs, config, seed, snapshots);
  out->handed_over = false;  // the samples are in out->node now
  out->filter_node = out->node;
  out->pose = alt.pose;
  out->confidence = alt.confidence;
  out->node_share = alt.node_weight_share;
  out->inlier_fraction = alt.inlier_fraction;
  out->spread_mm = alt.spread_mm;
  out->moved_locally = true;
  return Status::kOk;
}

void Localizer::choose_by_objects(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                  Span<ParticleSnapshot> snapshots, LocalizationResult* out) {
  float factors[kMaxNodes];
  unique_object_factors(map, recognition_, seeds_.span(), 1.0f, factors);
  float answer_factor = 1.0f;
  std::uint16_t answer_matched = 0;
  answer_support(map, factors, *out, &answer_factor, &answer_matched);
  // The scan share the answer explains at its pose (unconverged: the mean pose of its heaviest node).
  const float answer_inliers = out->inlier_fraction;
  float best_factor = answer_factor;
  float best_inliers = 0.0f;
  FinePoseResult best;
  FineSeed best_seed;
  bool found = false;
  for (const CandidateReport& c : out->candidates) {
    if (!c.candidate || c.coarse_status != Status::kOk || !(factors[c.node] > answer_factor)) continue;
    if (c.matched_points < kMinConflictMatches || 2 * c.matched_points < answer_matched) continue;
    if (out->converged && same_place(map, out->node, out->pose, c.node, c.coarse.planar())) continue;
    // Seeded in the node whose area holds the coarse pose (an object seen through a door puts the robot
    // in the room behind it, whose layout is where its scan is).
    const FineSeed coarse_seed{c.node, c.coarse.planar()};
    const FineSeed seed = config.seed_handoff ? seed_in_holder(map, coarse_seed) : coarse_seed;
    FinePoseResult r;
    if (fine_.estimate(map, Span<const FineSeed>(&seed, 1), obs.scan_mm.span(), config.fine,
                       Span<ParticleSnapshot>(), &r) != Status::kOk ||
        !r.converged) {
      continue;
    }
    if (out->converged && same_place(map, out->node, out->pose, r.node, r.pose)) continue;  // came back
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
  if (!found) return;
  best.snapshots_written = snapshots_of(map, obs, config, best_seed, snapshots);
  const std::uint16_t overruled = out->node;
  const std::uint16_t filter_iterations = out->iterations;
  settle(map, obs, config, best, out);
  out->iterations = static_cast<std::uint16_t>(out->iterations + filter_iterations);
  out->chosen_by_objects = true;
  out->objects_overruled_node = overruled;
}

void Localizer::check_conflicts(const Map& map, LocalizationResult* out) const {
  float factors[kMaxNodes];
  unique_object_factors(map, recognition_, seeds_.span(), 1.0f, factors);
  // The evidence against the answer must weigh as much as half the evidence for it.
  float answer_factor = 1.0f;
  std::uint16_t for_answer = 0;
  answer_support(map, factors, *out, &answer_factor, &for_answer);
  for (const CandidateReport& c : out->candidates) {
    if (!c.candidate || c.coarse_status != Status::kOk || !(factors[c.node] > 1.0f)) continue;
    if (c.matched_points < kMinConflictMatches || 2 * c.matched_points < for_answer) continue;
    if (same_place(map, out->node, out->pose, c.node, c.coarse.planar(), kConflictMm, kConflictDeg)) continue;
    out->objects_elsewhere = true;
    out->objects_elsewhere_node = c.node;
    return;
  }
}

void Localizer::check_object_poses(const Map& map, const Observation& obs, LocalizationResult* out) const {
  const Span<const Feature> map_features = map.features();
  const Pose2 answer_inverse = inverse(out->pose);
  for (const NodeRecognition& nr : recognition_.nodes) {
    Pose2 node_in_answer;
    if (map.relative_pose(out->node, nr.node, &node_in_answer) != Status::kOk) continue;  // cannot compare
    const Pose2 node_in_robot = compose(answer_inverse, node_in_answer);
    for (const std::uint16_t object : nr.common_objects) {
      if (map.has_twin(object)) continue;  // its points may be its twin's
      // Where the robot sees the object's matched points, and where the answer puts their map points
      // (robot frame, on the floor plane): centroids, so that no lever arm of a fitted turn enters.
      double seen_x = 0.0, seen_y = 0.0, map_x = 0.0, map_y = 0.0;
      std::size_t n = 0;
      for (const FeatureMatch& m : nr.matches) {
        if (m.object != object) continue;
        const Point3& p = obs.features[m.scene_feature].position_mm;
        const Point3& q = map_features[m.map_feature].position_mm;
        seen_x += p.x_mm;
        seen_y += p.y_mm;
        map_x += q.x_mm;
        map_y += q.y_mm;
        ++n;
      }
      if (n < kMinObjectPoseMatches) continue;
      const Point2 expected =
          transform(node_in_robot, Point2{static_cast<float>(map_x / n), static_cast<float>(map_y / n)});
      if (std::hypot(seen_x / n - expected.x_mm, seen_y / n - expected.y_mm) <= kObjectMisplacedMm) continue;
      out->object_disagrees = true;
      out->disagreeing_object = object;
      return;
    }
  }
}

Status Localizer::check_look_alikes(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                    LocalizationResult* out) {
  float factors[kMaxNodes];
  unique_object_factors(map, recognition_, seeds_.span(),
                        config.object_evidence > 0.0f ? config.object_evidence : 1.0f, factors);
  // Every seed at another place than the answer (of any node, the chosen one too: a corridor whose
  // doors look alike) gets a fine pose of its own, once per place.
  StaticVector<FineSeed, 2 * kMaxFineSeeds>& checked = checked_places_;
  checked.clear();
  float answer_factor = 1.0f;
  std::uint16_t answer_matched = 0;
  answer_support(map, factors, *out, &answer_factor, &answer_matched);
  for (const FineSeed& seed : seeds_) {
    // Objects favour the answer's place over this one: not a look-alike, whatever the laser says.
    // (A pose that did not converge still counts: a place the laser cannot rule out.)
    if (answer_factor > factors[seed.node]) continue;
    if (same_place(map, out->node, out->pose, seed.node, seed.coarse)) continue;
    bool seen = false;
    for (const FineSeed& c : checked)
      seen = seen || same_place(map, c.node, c.coarse, seed.node, seed.coarse);
    if (seen) continue;
    FinePoseResult r;
    if (fine_.estimate(map, Span<const FineSeed>(&seed, 1), obs.scan_mm.span(), config.fine,
                       Span<ParticleSnapshot>(), &r) != Status::kOk) {
      continue;
    }
    (void)checked.push_back(FineSeed{r.node, r.pose});
    (void)checked.push_back(seed);
    if (same_place(map, out->node, out->pose, r.node, r.pose)) continue;  // it came back to the answer
    const float ratio = out->inlier_fraction > 0.0f ? r.inlier_fraction / out->inlier_fraction : 1.0f;
    if (ratio <= out->look_alike_ratio) continue;
    out->look_alike_ratio = ratio;
    if (ratio >= kLookAlikeMinRatio) {
      out->look_alike = true;
      out->look_alike_node = r.node;
      out->look_alike_pose = r.pose;
    }
  }
  return Status::kOk;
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
    if (s == Status::kNoCandidates && config.laser_guess && !obs.scan_mm.empty())
      f = Fallback::kNothingRecognized;
  }
  if (f != Fallback::kNone) s = localize_laser_only(map, obs, config, snapshots, out);
  if (f == Fallback::kNothingRecognized) out->nothing_recognized = true;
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
  out->best_fit_inliers = out->inlier_fraction;
  if (!out->converged) {
    const LaserSearchSeed* top = nullptr;
    for (const LaserSearchSeed& s : laser_seeds_) {
      if (top == nullptr || s.overlap > top->overlap) top = &s;
    }
    FinePoseResult r;
    if (top != nullptr &&
        fine_.estimate(map, Span<const FineSeed>(&top->seed, 1), obs.scan_mm.span(), config.fine,
                       Span<ParticleSnapshot>(), &r) == Status::kOk &&
        r.inlier_fraction > out->best_fit_inliers) {
      out->best_fit_inliers = r.inlier_fraction;
    }
  }
  if (config.unseen_check && out->converged && config.fine.variant == FineVariant::kDefault) {
    out->unseen = !map_has_seen(map, out->node, out->pose);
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
  // The grid's overlaps are coarse: every seed at another place also gets a fine pose of its own, as
  // after recognition (no object speaks for any place here).
  if (out->converged && config.fine.variant == FineVariant::kDefault && config.look_alike_check) {
    recognition_.nodes.clear();
    recognition_.recognized_labels.clear();
    out->status = check_look_alikes(map, obs, config, out);
  }
  return out->status;
}

}  // namespace hybridloc::algo
