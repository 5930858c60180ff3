// What follows the fine pose, as one table of steps (docs/fine_pose.md, "After the filter").
//
// Two kinds of step:
//  - a *refiner* may replace the answer (the region hand-over, the objects' choice, the local search,
//    the laser's guess when nothing was recognized);
//  - a *veto* leaves the answer as it is and may mark it `ambiguous` (or `not_localized`) with a reason
//    and, where it has one, the other place it could not rule out.
// Refiners run first, in table order; then every veto in scope runs, in table order, which is also
// their priority: the first that fires gives the answer's reason and other place (the later ones are
// still run and traced: their measures, e.g. the look-alike ratio, are reported).
//
// Each row is a name (the `--fine-ablate` name), whether it is on by default, which answers it looks at,
// and a function over one explicit context. A step keeps no state between calls; the context holds the
// scratch tools it may use (the fine pose estimator, the local search). A new veto is one row and one
// function (tests/algo/test_post_filter.cpp shows it).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/recognition.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"

namespace hybridloc::algo {

struct LocalizerConfig;
struct LocalizationResult;
class Localizer;
class LocalPoseSearch;

// What a localization answers: `localized` (one place), `ambiguous` (a place is named, but a veto
// could not rule out another) or `not_localized` (no place is named).
enum class PlaceAnswer : std::uint8_t { kLocalized, kAmbiguous, kNotLocalized };

// Why an answer is not `localized` (the veto that decided it). kOther: a step added outside this table.
enum class AmbiguityReason : std::uint8_t {
  kNone,
  kUnmapped,           // laser only, and no layout explains enough of the scan: not_localized
  kNothingRecognized,  // the place is the laser's guess
  kNotConverged,
  kLayoutFloor,
  kObjectsElsewhere,
  kObjectMisplaced,
  kOnlyTwins,
  kLookAlike,
  kUnseen,
  kLaserRunnerUp,
  kOther,
};

// Why the laser alone answered (localize_with_fallback()).
enum class Fallback : std::uint8_t { kNone, kNoFeatures, kNothingRecognized };

enum class StepKind : std::uint8_t { kRefiner, kVeto };
// kAlways: part of the answer's meaning, never switched off (not in the ablation list).
enum class StepDefault : std::uint8_t { kAlways, kOn, kOff };

// Which answers a step looks at (bits of PostFilterStep::scope).
inline constexpr std::uint8_t kScopeObjects = 1u << 0;         // answers of localize() (objects recognized)
inline constexpr std::uint8_t kScopeLaserOnly = 1u << 1;       // answers of the laser alone
inline constexpr std::uint8_t kScopeNoCandidates = 1u << 2;    // localize() found no candidate (refiners)
inline constexpr std::uint8_t kScopeConverged = 1u << 3;       // only converged answers
inline constexpr std::uint8_t kScopeDefaultVariant = 1u << 4;  // only FineVariant::kDefault
inline constexpr std::uint8_t kScopeAnyAnswer = kScopeObjects | kScopeLaserOnly;

// Rows a table may have (a step's on/off is one bit of LocalizerConfig::steps_toggled).
inline constexpr std::size_t kMaxPostFilterSteps = 32;

// Everything a step may look at, and the scratch tools it may use. Built by the Localizer for one
// answer; nothing in it outlives the call.
struct StepContext {
  const Map& map;
  const Observation& obs;
  const LocalizerConfig& config;
  const RecognitionResult& recognition;  // empty for the laser alone
  Span<const FineSeed> seeds;            // the filter's seeds
  Span<ParticleSnapshot> snapshots;      // the caller's buffer for the answer's samples (may be empty)
  FinePoseEstimator& fine;
  LocalPoseSearch& local_search;
  Localizer& localizer;                               // the laser's guess runs the laser-only localization
  StaticVector<FineSeed, 2 * kMaxFineSeeds>& places;  // scratch: places a veto has already checked
};

// What a veto found: the other place it could not rule out (has_other), the object it is about, and
// the figure it measured (traced whether it fired or not; the look-alike ratio, say).
struct VetoFinding {
  bool has_other = false;
  std::uint16_t other_node = 0;
  Pose2 other_pose;  // {R} in other_node's frame
  std::uint16_t object = 0;
  float measure = 0.0f;
};

// A refiner returns true when it replaced the answer. A veto returns true when it fires.
using RefinerFn = bool (*)(StepContext& ctx, LocalizationResult* answer);
using VetoFn = bool (*)(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
// A veto's reason, one sentence; the text must outlive the answer (static storage).
using ReasonFn = const char* (*)(const LocalizationResult& answer);

struct PostFilterStep {
  const char* name;  // also its --fine-ablate name
  StepKind kind;
  StepDefault by_default;
  std::uint8_t scope;  // kScope* bits
  RefinerFn refine;    // refiners
  VetoFn veto;         // vetoes
  AmbiguityReason reason;
  PlaceAnswer answer;  // vetoes: what the answer becomes when it fires
  ReasonFn reason_text;
  const char* when_off;  // what switching it off leaves, one line (the ablation list)
};

// One line of the answer's trace: a step that ran, and what it did.
enum class StepOutcome : std::uint8_t { kPassed, kReplaced, kFlagged };
struct StepTrace {
  std::uint8_t step = 0;  // row index in the table the answer was made with
  StepOutcome outcome = StepOutcome::kPassed;
  bool has_other = false;
  std::uint16_t other_node = 0;  // refiners: the answer's node before; vetoes: the other place
  float measure = 0.0f;
};

// The built-in table (post_filter_steps.cpp), in the order the steps run.
inline constexpr std::size_t kPostFilterStepCount = 14;
extern const PostFilterStep kPostFilterSteps[kPostFilterStepCount];
static_assert(kPostFilterStepCount <= kMaxPostFilterSteps, "one bit per step in steps_toggled");

// Whether row `index` of config.steps is on (its default, unless toggled).
bool step_on(const LocalizerConfig& config, std::size_t index);
// Whether the row named `name` of config.steps is on (false when the table has no such row).
bool step_on(const LocalizerConfig& config, const char* name);
// The row index of `name` in `steps`, or -1.
int find_step(Span<const PostFilterStep> steps, const char* name);

// Runs the refiners in scope over the answer, then the vetoes in scope; sets the answer's ambiguity,
// reason, other place and trace. `scope` says which answer this is (kScopeObjects, kScopeLaserOnly or
// kScopeNoCandidates).
void run_refiners(StepContext& ctx, std::uint8_t scope, LocalizationResult* answer);
void run_vetoes(StepContext& ctx, std::uint8_t scope, LocalizationResult* answer);

// The built-in steps' functions (post_filter_steps.cpp; tests call them on their own too).
bool hand_over_region(StepContext& ctx, LocalizationResult* answer);
bool choose_by_objects(StepContext& ctx, LocalizationResult* answer);
bool search_locally(StepContext& ctx, LocalizationResult* answer);
bool guess_by_laser(StepContext& ctx, LocalizationResult* answer);
bool veto_unmapped(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_guessed(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_not_converged(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_layout_floor(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_objects_elsewhere(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_object_misplaced(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_only_twins(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_look_alike(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_unseen(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);
bool veto_runner_up(StepContext& ctx, const LocalizationResult& answer, VetoFinding* finding);

// The filter's per-node factors (object_evidence), kMaxNodes entries: exp(evidence * u), u the number of
// recognized labels the seeded node holds less the fewest any seeded node holds (a seed node that is
// not in `rec` holds none); 1 for nodes that are not seeded.
void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors);
// The steps' per-node factors (conflict, look_alike, object_choice): exp(evidence * u), u the number of
// the seeded node's recognized objects that have no twin (Map::has_twin): one object at one place,
// whichever nodes saw it (an office's poster seen from the corridor through its door counts for both);
// 1 for nodes without such objects.
void unique_object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds,
                           float evidence, float* factors);

// A fine pose of its own from one seed, for a step: no object factors, no samples kept.
Status fine_from_seed(StepContext& ctx, const FineSeed& seed, FinePoseResult* out);

// The seed in the node whose area holds its pose (seed_handoff); the seed itself when no area holds it.
FineSeed seed_in_holder(const Map& map, const FineSeed& seed);
// The fine pose's result becomes the answer (its node is the filter's node; not handed over).
void take_fine_pose(const FinePoseResult& fine, LocalizationResult* answer);

// What speaks for the answer's place: the largest of `factors` and of the matched-point counts over the
// candidates that are the answer's node, the node its samples converged in (before a hand-over), or
// whose coarse pose lies at the answer's place (within kConflictMm / kConflictDeg).
void answer_support(const Map& map, const float* factors, const LocalizationResult& answer, float* factor,
                    std::uint16_t* matched);

// Whether pose a (in node na's frame) and pose b (in node nb's frame) are one place of the map: within
// within_mm and within_deg through the map's arcs. Unrelated nodes are never one place.
bool same_place(const Map& map, std::uint16_t na, const Pose2& a, std::uint16_t nb, const Pose2& b,
                double within_mm = kSamePlaceMm, double within_deg = kSamePlaceDeg);

}  // namespace hybridloc::algo
