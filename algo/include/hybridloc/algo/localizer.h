// The three stages in one call: recognition -> coarse pose per candidate ->
// fine pose over all candidates. A Localizer holds all its scratch memory
// (about a few megabytes): keep it in static storage.
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/laser_search.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/recognition.h"
#include "hybridloc/algo/rigid_fit.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct LocalizerConfig {
  RecognitionConfig recognition;
  FinePoseConfig fine;
  LaserSearchConfig laser_search;   // localize_laser_only()
  float coarse_inlier_mm = 200.0f;  // trimmed refit of the coarse pose drops residuals above this
  // When the fine pose lies in the area (MapNode::region_mm) of another node, hand
  // it over to that node and refine it there (docs/decisions.md). Off: the node is
  // where the samples converged, as in the paper.
  bool region_handoff = true;
  // kDefault: objects decide between look-alike layouts. Every candidate node's samples get, at every
  // iteration of the fine pose, a factor exp(object_evidence * u) on their weight, u being the number
  // of the node's recognized objects that no other candidate node has in common with the scene (a
  // twin, the same label in two places, is evidence for both: it counts for neither). 0 turns it off.
  float object_evidence = 0.7f;
};

// The per-node factors above (kMaxNodes entries; 1 for nodes without unique objects).
void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors);

struct CandidateReport {
  std::uint16_t node = 0;
  StaticVector<std::uint16_t, kMaxObjectsPerNode> common_objects;  // map object indices
  bool has_vicinity = false;
  float vicinity_probability = 0.0f;
  bool candidate = false;              // kept after the vicinity threshold
  Status coarse_status = Status::kOk;  // kOk when a coarse pose was fitted
  Pose6 coarse;                        // {R} in {N}, 6-DOF
  std::uint16_t matched_points = 0;
};

struct LocalizationResult {
  Status status = Status::kOk;
  std::uint16_t node = 0;
  Pose2 pose;                                           // {R} in the chosen node's frame
  StaticVector<CandidateReport, kMaxNodes> candidates;  // every node with a common object
  StaticVector<Label, kMaxObjects> recognized;
  std::uint16_t iterations = 0;
  bool converged = false;
  float confidence = 0.0f;
  float node_share = 0.0f;       // weight the chosen node held at the last iteration
  float inlier_fraction = 0.0f;  // scan points within 50 mm of the chosen node's layout at the pose
  float spread_mm = 0.0f;        // the samples' spread (eq. 11) at the last iteration
  std::uint16_t snapshots_written = 0;
  bool handed_over = false;       // the pose was handed over from the filter's node
  std::uint16_t filter_node = 0;  // the node the samples converged into
  // localize_laser_only(): the best overlap of the runner-up node over the chosen node's (0..1;
  // near 1: the layouts of two places fit the scan alike). 0 after localize().
  bool laser_only = false;
  float runner_up_ratio = 0.0f;
};

class Localizer {
 public:
  Status localize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                  Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // With the scan alone (the camera is down or saw nothing): every node is a candidate, seeded by a
  // grid search over its area (laser_search.h), then the fine pose over all those seeds.
  Status localize_laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // What the firmware answers with: localize(), or the laser alone over all nodes
  // (localize_laser_only) when the observation has no feature (the camera is down or saw nothing).
  // *fallback (optional) says whether it did. Falling back also when nothing was recognized or the
  // samples did not converge was measured and dropped: on generated office floors it turned
  // ambiguous answers into wrong places (office seed 3: 5 % -> 9 %; docs/decisions.md).
  enum class Fallback : std::uint8_t { kNone, kNoFeatures };
  Status localize_with_fallback(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                Span<ParticleSnapshot> snapshots, LocalizationResult* out,
                                Fallback* fallback);

  // The stages on their own (benchmarks, tests). Each validates its input.
  Status recognize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                   RecognitionResult* out);
  Status coarse(const Map& map, const Observation& obs, const LocalizerConfig& config,
                const RecognitionResult& recognition, LocalizationResult* out);
  Status fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
              Span<ParticleSnapshot> snapshots, LocalizationResult* out);

 private:
  Recognizer recognizer_;
  FinePoseEstimator fine_;
  RecognitionResult recognition_;
  StaticVector<FineSeed, kMaxFineSeeds> seeds_;
  LaserGlobalSearch laser_search_;
  StaticVector<LaserSearchSeed, kMaxFineSeeds> laser_seeds_;
  StaticVector<Point3, kMaxCorrespondences> from_;
  StaticVector<Point3, kMaxCorrespondences> to_;
};

}  // namespace hybridloc::algo
