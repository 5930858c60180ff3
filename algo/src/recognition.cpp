// Stage 1, perception: descriptor matching per landmark object, spectral
// matching per node, common objects and vicinity probability. See
// docs/recognition.md.
#include "hybridloc/algo/recognition.h"

#include <cmath>

#include "hybridloc/algo/eigen.h"

namespace hybridloc::algo {

namespace {

using Lane = Eigen::Array<float, static_cast<int>(Recognizer::kLanes), 1>;
using ConstLaneMap = Eigen::Map<const Lane>;
using LaneMap = Eigen::Map<Lane>;

// Squared norm given to padding columns: never the nearest or second nearest.
constexpr float kPaddingNorm2 = 1e30f;
static_assert(Recognizer::kSceneBlock == 4, "match_object's kernel keeps four dot-product lanes");
// A descriptor of zeros for the unused slots of the last scene block.
const Descriptor kZeroDescriptor{};

bool finite_feature(const Feature& f) {
  if (!is_finite(f.position_mm)) return false;
  for (float v : f.descriptor.v) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// The two smallest of n values (n >= 2), in order.
void two_smallest(const float* v, std::size_t n, float* first, float* second) {
  float a = v[0] < v[1] ? v[0] : v[1];
  float b = v[0] < v[1] ? v[1] : v[0];
  for (std::size_t i = 2; i < n; ++i) {
    if (v[i] < a) {
      b = a;
      a = v[i];
    } else if (v[i] < b) {
      b = v[i];
    }
  }
  *first = a;
  *second = b;
}

}  // namespace

Status validate_recognition_config(const RecognitionConfig& c) {
  const float values[] = {c.ratio_test,         c.max_descriptor_distance, c.pair_sigma_mm,
                          c.pair_max_diff_mm,   c.depth_sigma_mm_at_1m,    c.min_pair_distance_mm,
                          c.min_eigen_fraction, c.vicinity_threshold,      c.alpha_per_mm,
                          c.beta_per_deg};
  for (float v : values) {
    if (!std::isfinite(v)) return Status::kInvalidArgument;
  }
  const bool ok = c.ratio_test > 0.0f && c.ratio_test <= 1.0f && c.max_descriptor_distance > 0.0f &&
                  c.pair_sigma_mm > 0.0f && c.pair_max_diff_mm > 0.0f && c.depth_sigma_mm_at_1m >= 0.0f &&
                  c.min_pair_distance_mm >= 0.0f && c.power_iterations >= 1 && c.min_eigen_fraction >= 0.0f &&
                  c.min_eigen_fraction <= 1.0f && c.min_object_matches >= 1 && c.landmark_min_features >= 1 &&
                  c.alpha_per_mm >= 0.0f && c.beta_per_deg >= 0.0f;
  return ok ? Status::kOk : Status::kInvalidArgument;
}

Status Recognizer::recognize(const Map& map, const Observation& obs, const RecognitionConfig& config,
                             RecognitionResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  out->nodes.clear();
  out->recognized_labels.clear();
  out->correspondence_overflows = 0;
  if (map.node_count() == 0) return Status::kNoNodes;
  if (!map.finalized()) return Status::kMapNotFinalized;
  HL_TRY(validate_recognition_config(config));
  if (obs.features.empty()) return Status::kEmptyInput;
  for (std::size_t i = 0; i < obs.features.size(); ++i) {
    const Feature& f = obs.features[i];
    if (!finite_feature(f)) return Status::kNonFiniteInput;
    scene_points_mm_[i] = f.position_mm;
    float n2 = 0.0f;
    for (float v : f.descriptor.v) n2 += v * v;
    scene_norm2_[i] = n2;
  }
  const Span<const Feature> map_features = map.features();
  for (std::size_t i = 0; i < map_features.size(); ++i) map_points_mm_[i] = map_features[i].position_mm;

  for (std::size_t node = 0; node < map.node_count(); ++node) {
    NodeRecognition* result = out->nodes.emplace_default();
    if (result == nullptr) return Status::kCapacityExceeded;  // cannot happen: kMaxNodes slots
    result->node = static_cast<std::uint16_t>(node);
    const Status s = recognize_node(map, obs, result->node, config, result, &out->correspondence_overflows);
    if (s != Status::kOk) {  // not expected with a validated config; leave no partial result
      out->nodes.clear();
      out->recognized_labels.clear();
      return s;
    }
    if (result->common_objects.empty()) {
      out->nodes.pop_back();
      continue;
    }
    for (std::uint16_t o : result->common_objects) {
      const Label& label = map.object(o).label;
      bool seen = false;
      for (const Label& l : out->recognized_labels) seen = seen || l == label;
      if (!seen) (void)out->recognized_labels.push_back(label);  // capacity kMaxObjects: fits
    }
  }
  return out->nodes.empty() ? Status::kNoCandidates : Status::kOk;
}

Status Recognizer::recognize_node(const Map& map, const Observation& obs, std::uint16_t node,
                                  const RecognitionConfig& config, NodeRecognition* result,
                                  std::uint32_t* overflows) {
  candidates_.clear();
  candidate_matches_.clear();
  const MapNode& n = map.node(node);
  for (std::uint16_t o : n.objects) {
    if (map.object(o).feature_count < config.landmark_min_features) continue;
    load_object(map, o);
    match_object(map, obs, o, config, overflows);
  }
  if (candidates_.empty()) return Status::kOk;

  HL_TRY(spectral_.match(Span<const Point3>(scene_points_mm_, obs.features.size()),
                         Span<const Point3>(map_points_mm_, map.features().size()), candidates_.span(),
                         config, kept_));

  // Common objects: at least min_object_matches kept matches.
  Point3 scene_centroids_mm[kMaxObjectsPerNode];
  Point3 node_centroids_mm[kMaxObjectsPerNode];
  for (std::uint16_t o : n.objects) {
    std::size_t count = 0;
    for (std::uint16_t k : kept_) count += candidate_matches_[k].object == o ? 1 : 0;
    if (count < config.min_object_matches) continue;
    double s[3] = {0.0, 0.0, 0.0}, m[3] = {0.0, 0.0, 0.0};
    for (std::uint16_t k : kept_) {
      const FeatureMatch& fm = candidate_matches_[k];
      if (fm.object != o) continue;
      (void)result->matches.push_back(fm);  // at most kMaxCorrespondences kept
      const Point3& p = scene_points_mm_[fm.scene_feature];
      const Point3& v = map_points_mm_[fm.map_feature];
      s[0] += p.x_mm;
      s[1] += p.y_mm;
      s[2] += p.z_mm;
      m[0] += v.x_mm;
      m[1] += v.y_mm;
      m[2] += v.z_mm;
    }
    const std::size_t slot = result->common_objects.size();
    const double inv = 1.0 / static_cast<double>(count);
    scene_centroids_mm[slot] = Point3{static_cast<float>(s[0] * inv), static_cast<float>(s[1] * inv),
                                      static_cast<float>(s[2] * inv)};
    node_centroids_mm[slot] = Point3{static_cast<float>(m[0] * inv), static_cast<float>(m[1] * inv),
                                     static_cast<float>(m[2] * inv)};
    (void)result->common_objects.push_back(o);  // a node has at most kMaxObjectsPerNode objects
  }

  const std::size_t nc = result->common_objects.size();
  if (nc >= 2) {
    HL_TRY(vicinity_probability(Span<const Point3>(scene_centroids_mm, nc),
                                Span<const Point3>(node_centroids_mm, nc), config,
                                &result->vicinity_probability));
    result->has_vicinity = true;
    result->candidate = result->vicinity_probability >= config.vicinity_threshold;
    if (!result->candidate && nc >= 3) {
      HL_TRY(drop_inconsistent_object(scene_centroids_mm, node_centroids_mm, config, result));
    }
  } else {
    result->candidate = nc == 1;  // one common object: no vicinity, kept (paper §III-A)
  }
  return Status::kOk;
}

// Three or more common objects whose arrangement disagrees with the node's (eq. 1 below the
// threshold): the one object without which the others agree best is taken out (typically a twin seen
// from another place), with its matches, when the rest then pass. One at a time, down to two objects.
// A node that two or more objects place consistently is stronger evidence than a node of one common
// object, which stays a candidate without any check (paper §III-A).
Status Recognizer::drop_inconsistent_object(Point3* scene_centroids_mm, Point3* node_centroids_mm,
                                            const RecognitionConfig& config, NodeRecognition* result) {
  while (!result->candidate && result->common_objects.size() >= 3) {
    const std::size_t nc = result->common_objects.size();
    float best_p = -1.0f;
    std::size_t best_out = 0;
    Point3 scene[kMaxObjectsPerNode];
    Point3 node[kMaxObjectsPerNode];
    for (std::size_t out = 0; out < nc; ++out) {
      std::size_t k = 0;
      for (std::size_t i = 0; i < nc; ++i) {
        if (i == out) continue;
        scene[k] = scene_centroids_mm[i];
        node[k] = node_centroids_mm[i];
        ++k;
      }
      float p = 0.0f;
      HL_TRY(vicinity_probability(Span<const Point3>(scene, k), Span<const Point3>(node, k), config, &p));
      if (p > best_p) {
        best_p = p;
        best_out = out;
      }
    }
    if (best_p < config.vicinity_threshold) return Status::kOk;  // no single object explains it
    const std::uint16_t dropped = result->common_objects[best_out];
    for (std::size_t i = best_out; i + 1 < nc; ++i) {
      result->common_objects[i] = result->common_objects[i + 1];
      scene_centroids_mm[i] = scene_centroids_mm[i + 1];
      node_centroids_mm[i] = node_centroids_mm[i + 1];
    }
    result->common_objects.pop_back();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < result->matches.size(); ++i) {
      if (result->matches[i].object != dropped) result->matches[kept++] = result->matches[i];
    }
    (void)result->matches.resize_down(kept);  // kept <= size
    result->vicinity_probability = best_p;
    result->candidate = true;
    ++result->objects_dropped;
  }
  return Status::kOk;
}

// Transposes the object's descriptors into object_t_ (dimension-major), padded
// to a multiple of kLanes with zero descriptors of huge squared norm.
void Recognizer::load_object(const Map& map, std::uint16_t object) {
  const Span<const Feature> features = map.features_of(object);
  const std::size_t m = features.size();
  const std::size_t padded = (m + kLanes - 1) / kLanes * kLanes;
  object_padded_ = padded;
  for (std::size_t j = 0; j < padded; ++j) {
    if (j < m) {
      float n2 = 0.0f;
      for (std::size_t d = 0; d < kDescriptorDim; ++d) {
        const float v = features[j].descriptor.v[d];
        object_t_[d * padded + j] = v;
        n2 += v * v;
      }
      object_norm2_[j] = n2;
    } else {
      for (std::size_t d = 0; d < kDescriptorDim; ++d) object_t_[d * padded + j] = 0.0f;
      object_norm2_[j] = kPaddingNorm2;
    }
  }
}

// Nearest and second-nearest model feature of the loaded object for every scene
// feature, with |q - m|^2 = |q|^2 + |m|^2 - 2 q.m. kSceneBlock scene features
// share each load of a kLanes-wide column block; the lane-wise two smallest
// values are kept on the fly and the index of the nearest is looked up only for
// scene features that pass both tests.
void Recognizer::match_object(const Map& map, const Observation& obs, std::uint16_t object,
                              const RecognitionConfig& config, std::uint32_t* overflows) {
  const MapObject& mo = map.object(object);
  const std::size_t m = mo.feature_count;
  const std::size_t padded = object_padded_;
  const float max2 = config.max_descriptor_distance * config.max_descriptor_distance;
  const float ratio2 = config.ratio_test * config.ratio_test;
  const std::size_t scene_count = obs.features.size();
  const Lane big = Lane::Constant(3e38f);

  for (std::size_t s0 = 0; s0 < scene_count; s0 += kSceneBlock) {
    const float* q[kSceneBlock];
    for (std::size_t k = 0; k < kSceneBlock; ++k) {
      q[k] = s0 + k < scene_count ? obs.features[s0 + k].descriptor.v : kZeroDescriptor.v;
    }
    Lane best1[kSceneBlock], best2[kSceneBlock];
    for (std::size_t k = 0; k < kSceneBlock; ++k) {
      best1[k] = big;
      best2[k] = big;
    }
    for (std::size_t jb = 0; jb < padded; jb += kLanes) {
      Lane dot0 = Lane::Zero(), dot1 = Lane::Zero(), dot2 = Lane::Zero(), dot3 = Lane::Zero();
      const float* column = object_t_ + jb;
#pragma GCC unroll 4
      for (std::size_t d = 0; d < kDescriptorDim; ++d) {
        const ConstLaneMap t(column + d * padded);
        dot0 += t * q[0][d];
        dot1 += t * q[1][d];
        dot2 += t * q[2][d];
        dot3 += t * q[3][d];
      }
      const ConstLaneMap norm2(object_norm2_ + jb);
      const Lane* dots[kSceneBlock] = {&dot0, &dot1, &dot2, &dot3};
      for (std::size_t k = 0; k < kSceneBlock; ++k) {
        const Lane e = norm2 - 2.0f * (*dots[k]);
        LaneMap(rows_ + k * kPaddedObjectFeatures + jb) = e;
        best2[k] = best2[k].min(best1[k].max(e));
        best1[k] = best1[k].min(e);
      }
    }
    for (std::size_t k = 0; k < kSceneBlock && s0 + k < scene_count; ++k) {
      const std::size_t s = s0 + k;
      // Absolute gate first, on the lane minimum: most scene features stop here.
      if (best1[k].minCoeff() + scene_norm2_[s] > max2) continue;
      float lanes[2 * kLanes];
      LaneMap first(lanes), second(lanes + kLanes);
      first = best1[k];
      second = best2[k];
      float e1 = 0.0f, e2 = 0.0f;
      two_smallest(lanes, 2 * kLanes, &e1, &e2);
      // Rounding of |q|^2 + |m|^2 - 2 q.m can go slightly below zero.
      const float d1_2 = e1 + scene_norm2_[s] > 0.0f ? e1 + scene_norm2_[s] : 0.0f;
      const float d2_2 = e2 + scene_norm2_[s] > 0.0f ? e2 + scene_norm2_[s] : 0.0f;
      if (m >= 2 && !(d1_2 < ratio2 * d2_2)) continue;  // Lowe's ratio test, per object
      const float* row = rows_ + k * kPaddedObjectFeatures;
      std::size_t j = 0;
      while (j + 1 < m && row[j] != e1) ++j;
      Correspondence c;
      c.a = static_cast<std::uint16_t>(s);
      c.b = static_cast<std::uint16_t>(mo.first_feature + j);
      c.score = 1.0f - 0.5f * std::sqrt(d1_2) / config.max_descriptor_distance;  // in [0.5, 1]
      add_candidate(c, FeatureMatch{c.a, c.b, object}, overflows);
    }
  }
}

// Appends a candidate; when the node's candidates are full, the lowest-scored
// one (the new one included) is dropped and counted.
void Recognizer::add_candidate(const Correspondence& c, const FeatureMatch& m, std::uint32_t* overflows) {
  if (!candidates_.full()) {
    (void)candidates_.push_back(c);
    (void)candidate_matches_.push_back(m);
    return;
  }
  ++*overflows;
  std::size_t worst = 0;
  for (std::size_t i = 1; i < candidates_.size(); ++i) {
    if (candidates_[i].score < candidates_[worst].score) worst = i;
  }
  if (c.score > candidates_[worst].score) {
    candidates_[worst] = c;
    candidate_matches_[worst] = m;
  }
}

}  // namespace hybridloc::algo
