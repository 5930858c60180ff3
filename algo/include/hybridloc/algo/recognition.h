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
// vicinity probability and stays a candidate. With three or more common objects
// below the threshold, the one object without which the rest agree is dropped
// (a twin seen from elsewhere) when the rest then pass.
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
  float ratio_test = 0.8f;               // nearest / second-nearest descriptor distance
  float max_descriptor_distance = 0.6f;  // absolute gate on the nearest distance (unit descriptors)
  float pair_sigma_mm = 60.0f;           // spectral matching: tolerance of pairwise 3D distances
  float pair_max_diff_mm = 180.0f;       // pairs whose distances differ more have zero affinity
  // Stereo depth noise grows with the square of the range: each point adds
  // (depth_sigma_mm_at_1m * (range_mm / 1000)^2)^2 to the pair variance, and the
  // gate pair_max_diff_mm widens in proportion (see docs/recognition.md).
  float depth_sigma_mm_at_1m = 5.0f;
  float min_pair_distance_mm = 30.0f;        // pairs closer than this carry no geometric evidence
  int power_iterations = 30;                 // principal eigenvector iterations
  float min_eigen_fraction = 0.05f;          // greedy selection stops below this fraction of the max
  std::uint16_t min_object_matches = 5;      // kept matches for an object to count as recognized
  std::uint16_t landmark_min_features = 11;  // "more than 10 features" makes an object a landmark
  float vicinity_threshold = 0.5f;           // eq. 1: candidates below are dropped
  float alpha_per_mm = 0.01f;                // eq. 2: weight of distance differences
  float beta_per_deg = 0.05f;                // eq. 2: weight of angle differences
};

// kInvalidArgument when a value is non-finite or outside its range (ratio_test in
// (0, 1], positive sigmas and distances, min_eigen_fraction in [0, 1], ...).
// Every entry point below checks it.
Status validate_recognition_config(const RecognitionConfig& config);

struct FeatureMatch {
  std::uint16_t scene_feature = 0;  // index into Observation::features
  std::uint16_t map_feature = 0;    // index into Map::features()
  std::uint16_t object = 0;         // index into Map::objects()
};

struct NodeRecognition {
  std::uint16_t node = 0;
  StaticVector<std::uint16_t, kMaxObjectsPerNode> common_objects;  // map object indices
  StaticVector<FeatureMatch, kMaxCorrespondences> matches;         // consistent matches of those objects
  bool has_vicinity = false;                                       // false when fewer than two common objects
  float vicinity_probability = 0.0f;                               // eq. 1, valid when has_vicinity
  bool candidate = false;                                          // survives the vicinity threshold
  // Common objects taken out because the others agreed without them (eq. 1 below the threshold with
  // them, at or above it without: recognition.cpp, drop_inconsistent_object).
  std::uint8_t objects_dropped = 0;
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
  enum class Pair : std::uint8_t { kNeutral, kAgree, kDisagree };
  Pair relation(std::size_t i, std::size_t j, std::size_t n) const;
  void build_affinity(std::size_t n, const RecognitionConfig& config);
  void principal_eigenvector(std::size_t n, int iterations);
  std::size_t greedy_select(std::size_t n, float min_eigen_fraction);
  std::size_t consistency_pass(std::size_t accepted, std::size_t n);

  float affinity_[kMaxCorrespondences * kMaxCorrespondences];  // n x n, row-major, stride n
  float eigen_[kMaxCorrespondences];
  float scratch_[kMaxCorrespondences];
  // Candidate geometry, structure of arrays: scene point, model point, extra
  // depth variance (mm^2), and the point indices.
  float ax_[kMaxCorrespondences], ay_[kMaxCorrespondences], az_[kMaxCorrespondences];
  float bx_[kMaxCorrespondences], by_[kMaxCorrespondences], bz_[kMaxCorrespondences];
  float depth_var_mm2_[kMaxCorrespondences];
  float row_a_mm2_[kMaxCorrespondences], row_b_mm2_[kMaxCorrespondences], row_w_[kMaxCorrespondences];
  std::uint16_t ia_[kMaxCorrespondences], ib_[kMaxCorrespondences];
  std::uint16_t order_[kMaxCorrespondences];     // candidate indices by descending eigenvector entry
  std::uint16_t accepted_[kMaxCorrespondences];  // candidate indices, greedy order
  std::uint16_t agree_[kMaxCorrespondences], informative_[kMaxCorrespondences];
  std::uint8_t state_[kMaxCorrespondences];
  // Pairs whose scene and model distances are both below min_pair_distance (bit i * n + j).
  std::uint64_t close_[kMaxCorrespondences * kMaxCorrespondences / 64];
  // Scene and model points already used by an accepted candidate (16-bit indices).
  std::uint64_t used_a_[65536 / 64] = {};
  std::uint64_t used_b_[65536 / 64] = {};
};

// Eq. 1-2 for n >= 2 common objects: centroids of the recognized objects in {R}
// and of the same objects in {N}, in the same order.
// Returns kTooFewPoints for n < 2.
Status vicinity_probability(Span<const Point3> scene_centroids_mm, Span<const Point3> node_centroids_mm,
                            const RecognitionConfig& config, float* probability);

// Holds megabytes of scratch: keep it in static storage.
class Recognizer {
 public:
  // Fills `out` (cleared first). kNoCandidates when no node has a common object.
  Status recognize(const Map& map, const Observation& obs, const RecognitionConfig& config,
                   RecognitionResult* out);

  // Scene features matched against a model object at once by the descriptor kernel.
  static constexpr std::size_t kSceneBlock = 4;
  // Model features per SIMD block of the descriptor kernel.
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kPaddedObjectFeatures = (kMaxFeaturesPerObject + kLanes - 1) / kLanes * kLanes;

 private:
  Status recognize_node(const Map& map, const Observation& obs, std::uint16_t node,
                        const RecognitionConfig& config, NodeRecognition* result, std::uint32_t* overflows);
  Status drop_inconsistent_object(Point3* scene_centroids_mm, Point3* node_centroids_mm,
                                  const RecognitionConfig& config, NodeRecognition* result);
  void load_object(const Map& map, std::uint16_t object);
  void match_object(const Map& map, const Observation& obs, std::uint16_t object,
                    const RecognitionConfig& config, std::uint32_t* overflows);
  void add_candidate(const Correspondence& c, const FeatureMatch& m, std::uint32_t* overflows);

  SpectralMatcher spectral_;
  StaticVector<Correspondence, kMaxCorrespondences> candidates_;
  StaticVector<FeatureMatch, kMaxCorrespondences> candidate_matches_;
  StaticVector<std::uint16_t, kMaxCorrespondences> kept_;
  // Positions of every scene feature ({R}) and map feature ({N}) for the matcher.
  Point3 scene_points_mm_[kMaxSceneFeatures];
  Point3 map_points_mm_[kMaxMapFeatures];
  float scene_norm2_[kMaxSceneFeatures];  // squared descriptor norms
  // The current object's descriptors transposed (dimension-major, padded to
  // kLanes with zero descriptors of huge norm) and their squared norms.
  std::size_t object_padded_ = 0;
  float object_t_[kDescriptorDim * kPaddedObjectFeatures];
  float object_norm2_[kPaddedObjectFeatures];
  // |m|^2 - 2 q.m for the kSceneBlock scene features of a block (|q - m|^2 - |q|^2).
  float rows_[kSceneBlock * kPaddedObjectFeatures];
};

}  // namespace hybridloc::algo
