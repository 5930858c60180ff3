// Stage 1, perception: recognize the map's objects among the scene features and
// pick candidate nodes (paper §III-A).
//
// Per node: every landmark object of the node proposes candidate correspondences
// (scene feature -> nearest model feature of that object, Lowe ratio test against
// the second nearest of the same object); spectral matching (Leordeanu & Hebert
// 2005) over all the node's correspondences keeps a geometrically consistent,
// one-to-one subset; an object with at least min_object_matches kept matches is
// recognized in that node. A node with >= 1 recognized object is a "common
// objects" node; its vicinity probability (eq. 1-2) decides whether it stays a
// candidate (>= threshold); a node with exactly one common object has no
// vicinity probability and stays a candidate.
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct RecognitionConfig {
  float ratio_test = 0.8f;                 // nearest / second-nearest descriptor distance
  float max_descriptor_distance = 0.6f;    // absolute gate on the nearest distance (unit descriptors)
  float pair_sigma_mm = 60.0f;             // spectral matching: tolerance of pairwise 3D distances
  float pair_max_diff_mm = 180.0f;         // pairs whose distances differ more have zero affinity
  float min_pair_distance_mm = 30.0f;      // pairs closer than this carry no geometric evidence
  int power_iterations = 30;               // principal eigenvector iterations
  float min_eigen_fraction = 0.05f;        // greedy selection stops below this fraction of the max
  std::uint16_t min_object_matches = 5;    // kept matches for an object to count as recognized
  std::uint16_t landmark_min_features = 11;  // "more than 10 features" makes an object a landmark
  float vicinity_threshold = 0.5f;         // eq. 1: candidates below are dropped
  float alpha_per_mm = 0.01f;              // eq. 2: weight of distance differences
  float beta_per_deg = 0.05f;              // eq. 2: weight of angle differences
};

struct FeatureMatch {
  std::uint16_t scene_feature = 0;  // index into Observation::features
  std::uint16_t map_feature = 0;    // index into Map::features()
  std::uint16_t object = 0;         // index into Map::objects()
};

struct NodeRecognition {
  std::uint16_t node = 0;
  StaticVector<std::uint16_t, kMaxObjectsPerNode> common_objects;  // map object indices
  StaticVector<FeatureMatch, kMaxCorrespondences> matches;         // consistent matches of those objects
  bool has_vicinity = false;         // false when fewer than two common objects
  float vicinity_probability = 0.0f; // eq. 1, valid when has_vicinity
  bool candidate = false;            // survives the vicinity threshold
};

struct RecognitionResult {
  // Every node with at least one common object, in node order.
  StaticVector<NodeRecognition, kMaxNodes> nodes;
  // Distinct labels recognized anywhere (by label, so two nodes' "E" count once).
  StaticVector<Label, kMaxObjects> recognized_labels;
  std::uint32_t correspondence_overflows = 0;  // candidate correspondences dropped for capacity
  std::size_t candidate_count() const {
    std::size_t n = 0;
    for (const auto& r : nodes) n += r.candidate ? 1 : 0;
    return n;
  }
};

// Candidate correspondence between two 3D point sets for spectral matching.
struct Correspondence {
  std::uint16_t a = 0;  // index into the first point set (scene)
  std::uint16_t b = 0;  // index into the second point set (model)
  float score = 1.0f;   // unary affinity (descriptor similarity), in (0, 1]
};

// Spectral matching on its own: keeps a one-to-one, pairwise-consistent subset of
// `candidates`; writes the indices (into `candidates`) of the kept ones.
// At most kMaxCorrespondences candidates.
class SpectralMatcher {
 public:
  Status match(Span<const Point3> points_a, Span<const Point3> points_b,
               Span<const Correspondence> candidates, const RecognitionConfig& config,
               VectorRef<std::uint16_t>& kept);

 private:
  float affinity_[kMaxCorrespondences * kMaxCorrespondences];
  float eigen_[kMaxCorrespondences];
  float scratch_[kMaxCorrespondences];
};

// Eq. 1-2 for n >= 2 common objects: centroids of the recognized objects in {R}
// and of the same objects in {N}, in the same order.
// Returns kTooFewPoints for n < 2.
Status vicinity_probability(Span<const Point3> scene_centroids_mm, Span<const Point3> node_centroids_mm,
                            const RecognitionConfig& config, float* probability);

class Recognizer {
 public:
  Status recognize(const Map& map, const Observation& obs, const RecognitionConfig& config,
                   RecognitionResult* out);

 private:
  SpectralMatcher spectral_;
  StaticVector<Correspondence, kMaxCorrespondences> candidates_;
  StaticVector<FeatureMatch, kMaxCorrespondences> candidate_matches_;
  StaticVector<std::uint16_t, kMaxCorrespondences> kept_;
};

}  // namespace hybridloc::algo
