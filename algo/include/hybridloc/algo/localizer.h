// The three stages in one call: recognition -> coarse pose per candidate ->
// fine pose over all candidates. A Localizer holds all its scratch memory
// (about a few megabytes): keep it in static storage.
#pragma once

#include <cstdint>

#include "hybridloc/algo/answer_covariance.h"
#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/laser_search.h"
#include "hybridloc/algo/local_search.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/post_filter.h"
#include "hybridloc/algo/recognition.h"
#include "hybridloc/algo/rigid_fit.h"
#include "hybridloc/algo/tuning.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct LocalizerConfig {
  RecognitionConfig recognition;
  FinePoseConfig fine;
  LaserSearchConfig laser_search;   // localize_laser_only()
  float coarse_inlier_mm = 200.0f;  // trimmed refit of the coarse pose drops residuals above this
  // kDefault: a coarse pose that lies in the area of another node also seeds that node, at the same
  // place (the node poses in the map relate the frames). The robot's surroundings are in the layout of
  // the node whose area it stands in, not always in that of the node whose objects it recognized.
  // Off (--fine-ablate seed_handoff): only the recognized nodes are seeded, as in the paper.
  bool seed_handoff = true;
  // kDefault: objects decide between look-alike layouts. Every candidate node's samples get, at every
  // iteration of the fine pose, a factor exp(object_evidence * u) on their weight, u being the number
  // of the recognized labels the node holds, less the fewest any seeded node holds (object_factors: a
  // twin, the same label in two places, raises both alike). 0 (--fine-ablate object_evidence) turns it
  // off.
  float object_evidence = 0.7f;
  // What follows the filter (post_filter.h): the table of refiners and vetoes, and which of its rows
  // are switched from their default (bit i: row i; set_step(), ablate()).
  Span<const PostFilterStep> steps{kPostFilterSteps, kPostFilterStepCount};
  std::uint32_t steps_toggled = 0;
};

// Switches the row named `name` of config->steps on or off; false when the table has no such row, or
// the row cannot be switched off (StepDefault::kAlways).
bool set_step(LocalizerConfig* config, const char* name, bool on);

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
  float node_share = 0.0f;  // weight the chosen node held at the last iteration
  // Scan points within kConfidenceInlierMm of the chosen node's layout at the pose; after a hand-over,
  // the better of the two nodes' layouts at that place (the node the samples converged in, and the
  // holder).
  float inlier_fraction = 0.0f;
  float spread_mm = 0.0f;  // the samples' spread (eq. 11) at the last iteration
  std::uint16_t snapshots_written = 0;
  bool handed_over = false;       // the pose was handed over from the filter's node
  std::uint16_t filter_node = 0;  // the node the samples converged into (the snapshots' node)
  // The laser alone answered (localize_laser_only(); fallback: why localize_with_fallback() did).
  bool laser_only = false;
  Fallback fallback = Fallback::kNone;
  // Laser alone: the best overlap of a seed at another place (of any node) over the best at the
  // answer's place (0..1; near 1: the layouts of two places fit the scan alike). 0 after localize().
  float runner_up_ratio = 0.0f;
  // Laser alone: the best fit of a layout found, as the fraction of the scan it explains: the answer's
  // inlier_fraction when the samples converged; otherwise the better of that and a fine pose of its own
  // from the grid search's best seed (the samples' mean may lie between two places).
  float best_fit_inliers = 0.0f;
  // The answer's uncertainty (answer_covariance.h): the weighted covariance of the final samples the
  // caller's snapshot buffer received, in the answer node's frame; not valid without samples.
  AnswerCovariance covariance;

  // After the filter (post_filter.h): what the first veto that fired says (kNone and localized: none
  // fired), the row that gave it, and the other place it could not rule out (the first fired veto
  // that has one).
  AmbiguityReason ambiguity = AmbiguityReason::kNone;
  PlaceAnswer answer = PlaceAnswer::kLocalized;
  const PostFilterStep* decided_by = nullptr;
  const char* reason = "";  // the deciding veto's sentence (static storage), "" when none fired
  bool has_other_place = false;
  std::uint16_t other_place = 0;  // map node index
  Pose2 other_pose;               // {R} in other_place's frame
  // Every step that ran, in order, with what it did and what it measured; `steps` is the table the
  // answer was made with.
  StaticVector<StepTrace, kMaxPostFilterSteps> trace;
  Span<const PostFilterStep> steps;

  // The trace entry of the step named `name`, or nullptr when it did not run.
  const StepTrace* traced(const char* name) const;
  bool replaced_by(const char* name) const;   // that refiner replaced the answer
  bool flagged_by(const char* name) const;    // that veto fired (first or not)
  float measured_by(const char* name) const;  // that step's measure, 0 when it did not run
};

class Localizer {
 public:
  using Fallback = algo::Fallback;

  Status localize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                  Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // With the scan alone (the camera is down or saw nothing): every node is a candidate, seeded by a
  // grid search over its area (laser_search.h), then the fine pose over all those seeds.
  Status localize_laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // What the firmware answers with: localize(), or the laser alone over all nodes
  // (localize_laser_only) when the observation has no feature (the camera is down or saw nothing).
  // When features were seen but no object was recognized (localize() says kNoCandidates), the
  // laser_guess step gives the laser's best guess (post_filter.h): an ambiguous answer that names a
  // place, never a localized one (docs/decisions.md), or not_localized when that guess explains too
  // little of the scan (the place is not in the map). *fallback (optional) says whether it fell
  // back, and why (also in LocalizationResult::fallback).
  Status localize_with_fallback(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                Span<ParticleSnapshot> snapshots, LocalizationResult* out,
                                Fallback* fallback);

  // The laser alone, the answer marked with why it was asked (localize_laser_only(), laser_guess).
  Status laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                    Span<ParticleSnapshot> snapshots, Fallback why, LocalizationResult* out);

  // A second look (look_again.h): the fine pose from `prior` (weighted samples: the earlier ones moved
  // by the odometry; resampled) and the new view's seeds (its recognition and coarse poses, when it
  // has features), weighed by the new scan and the new recognition; then the post-filter steps, which
  // also see `places` (the earlier places, moved) as seeds. `scratch` holds the initial samples
  // (min(config.fine.samples, scratch.size()) of them). kNoCandidates when prior is empty.
  Status look_again(const Map& map, const Observation& obs, const LocalizerConfig& config,
                    Span<const Particle> prior, Span<const FineSeed> places, Span<Particle> scratch,
                    Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // The stages on their own (benchmarks, tests). Each validates its input.
  Status recognize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                   RecognitionResult* out);
  // Stage 2: a coarse pose per candidate, into out->candidates; the fine pose's seeds into *seeds.
  Status coarse(const Map& map, const Observation& obs, const LocalizerConfig& config,
                const RecognitionResult& recognition, LocalizationResult* out, VectorRef<FineSeed>& seeds);
  // Stage 3: the fine pose from those seeds into the answer, before any post-filter step. With
  // `recognition` (kDefault, object_evidence > 0), the recognized objects weigh the samples of the
  // nodes that hold them (object_factors()).
  Status fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
              Span<const FineSeed> seeds, Span<ParticleSnapshot> snapshots, LocalizationResult* out,
              const RecognitionResult* recognition = nullptr);

 private:
  StepContext context(const Map& map, const Observation& obs, const LocalizerConfig& config,
                      const RecognitionResult& recognition, Span<ParticleSnapshot> snapshots);
  // The laser alone: the best fit of a layout found, and the runner-up's ratio.
  void measure_laser_only(StepContext& ctx, LocalizationResult* out);
  // look_again(): the initial samples (prior resampled, the new seeds' samples) into scratch.
  std::size_t look_samples(const LocalizerConfig& config, Span<const Particle> prior, Span<Particle> scratch);

  Recognizer recognizer_;
  FinePoseEstimator fine_;
  RecognitionResult recognition_;  // the last answer's (empty for the laser alone)
  StaticVector<FineSeed, kMaxFineSeeds> seeds_;
  StaticVector<FineSeed, 2 * kMaxFineSeeds> places_;  // the vetoes' scratch
  LaserGlobalSearch laser_search_;
  StaticVector<LaserSearchSeed, kMaxFineSeeds> laser_seeds_;
  LocalPoseSearch local_search_;
  StaticVector<Point3, kMaxCorrespondences> from_;
  StaticVector<Point3, kMaxCorrespondences> to_;
};

}  // namespace hybridloc::algo
