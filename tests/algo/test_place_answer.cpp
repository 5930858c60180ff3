// The answer-level vetoes of the post-filter table and classify_answer: the three answers from a
// localizer result, with their reasons (the thresholds cited from tuning.h).
#include <cstring>

#include "hybridloc/algo/local_search.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/post_filter.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
Map g_map;  // empty: the vetoes judged here look at the answer alone
Observation g_obs;
RecognitionResult g_rec;
FinePoseEstimator g_fine;
LocalPoseSearch g_search;
Localizer g_localizer;
StaticVector<FineSeed, 2 * kMaxFineSeeds> g_places;
LocalizationResult g_result;
LocalizerConfig g_cfg;

// Runs the vetoes in `scope` over g_result. The paper variant: the vetoes that look at objects and
// layouts (default variant only) are out of scope, those that judge the answer alone remain.
PlaceAnswer judge(std::uint8_t scope, const char** why = nullptr) {
  g_result.steps = g_cfg.steps;
  g_result.trace.clear();
  g_result.decided_by = nullptr;
  g_result.ambiguity = AmbiguityReason::kNone;
  g_result.answer = PlaceAnswer::kLocalized;
  g_result.reason = "";
  g_result.has_other_place = false;
  StepContext ctx{g_map,  g_obs,    g_cfg,       g_rec,   Span<const FineSeed>(), Span<ParticleSnapshot>(),
                  g_fine, g_search, g_localizer, g_places};
  run_vetoes(ctx, scope, &g_result);
  return classify_answer(Status::kOk, g_result, why);
}
}  // namespace

TEST_GROUP(PlaceAnswer){void setup() override{g_result = LocalizationResult();
g_cfg = LocalizerConfig();
g_cfg.fine.variant = FineVariant::kPaper;
g_result.inlier_fraction = 0.8f;  // the layout explains the scan
g_result.best_fit_inliers = 0.8f;
}
}
;

TEST(PlaceAnswer, ConvergedSamplesAreLocalized) {
  g_result.converged = true;
  const char* why = "unset";
  CHECK(judge(kScopeObjects, &why) == PlaceAnswer::kLocalized);
  STRCMP_EQUAL("", why);
  CHECK(g_result.ambiguity == AmbiguityReason::kNone);
  STRCMP_EQUAL("localized", place_answer_name(PlaceAnswer::kLocalized));
}

TEST(PlaceAnswer, SamplesThatDidNotConvergeAreAmbiguous) {
  g_result.converged = false;
  const char* why = "";
  CHECK(judge(kScopeObjects, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("the samples did not converge into one place", why);
  CHECK(g_result.ambiguity == AmbiguityReason::kNotConverged);
  STRCMP_EQUAL("not_converged", g_result.decided_by->name);
}

TEST(PlaceAnswer, ALookAlikeLayoutMakesALaserOnlyAnswerAmbiguous) {
  g_result.converged = true;
  g_result.laser_only = true;
  g_result.runner_up_ratio = kLaserOnlyMaxRunnerUpRatio + 0.01f;
  const char* why = "";
  CHECK(judge(kScopeLaserOnly, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("laser only: another place's layout fits the scan almost as well", why);
  CHECK(g_result.ambiguity == AmbiguityReason::kLaserRunnerUp);
  DOUBLES_EQUAL(kLaserOnlyMaxRunnerUpRatio + 0.01f, g_result.measured_by("runner_up"), 1e-6);
  g_result.runner_up_ratio = kLaserOnlyMaxRunnerUpRatio - 0.01f;
  CHECK(judge(kScopeLaserOnly) == PlaceAnswer::kLocalized);
  // After localize() (not laser only) the ratio is not looked at.
  g_result.runner_up_ratio = 1.0f;
  CHECK(judge(kScopeObjects) == PlaceAnswer::kLocalized);
  CHECK(g_result.traced("runner_up") == nullptr);
}

TEST(PlaceAnswer, ALaserOnlyAnswerThatNoLayoutExplainsIsNotLocalized) {
  g_result.converged = false;
  g_result.laser_only = true;
  g_result.fallback = Fallback::kNothingRecognized;
  g_result.best_fit_inliers = kUnmappedMaxInlierFraction - 0.01f;
  const char* why = "";
  CHECK(judge(kScopeLaserOnly, &why) == PlaceAnswer::kNotLocalized);
  STRCMP_EQUAL(
      "no object recognized, and no layout of the map explains 25 % of the scan: the place is not in the map",
      why);
  CHECK(g_result.ambiguity == AmbiguityReason::kUnmapped);
  g_result.best_fit_inliers = kUnmappedMaxInlierFraction + 0.01f;  // the laser's guess stands, ambiguous
  CHECK(judge(kScopeLaserOnly, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("no object recognized well enough for a pose: the place is the laser's best guess", why);
  // The later vetoes that fired are traced, the first one decides.
  CHECK(g_result.flagged_by("not_converged"));
  CHECK(g_result.ambiguity == AmbiguityReason::kNothingRecognized);
  // The camera down: the same unmapped place, said so.
  g_result.fallback = Fallback::kNoFeatures;
  g_result.best_fit_inliers = 0.1f;
  CHECK(judge(kScopeLaserOnly, &why) == PlaceAnswer::kNotLocalized);
  STRCMP_EQUAL("laser only, and no layout of the map explains 25 % of the scan: the place is not in the map",
               why);
  // After localize() (objects recognized) the laser-only fit is not looked at.
  g_result.converged = true;
  CHECK(judge(kScopeObjects) == PlaceAnswer::kLocalized);
}

TEST(PlaceAnswer, ARefusedLocalizationIsNotLocalizedWithTheStatusAsReason) {
  g_result.converged = true;  // stale from an earlier call: the status decides
  (void)judge(kScopeObjects);
  const char* why = "";
  CHECK(classify_answer(Status::kNoCandidates, g_result, &why) == PlaceAnswer::kNotLocalized);
  STRCMP_EQUAL(status_message(Status::kNoCandidates), why);
  STRCMP_EQUAL("not_localized", place_answer_name(PlaceAnswer::kNotLocalized));
  STRCMP_EQUAL("ambiguous", place_answer_name(PlaceAnswer::kAmbiguous));
}

TEST(PlaceAnswer, ALayoutThatExplainsLittleOfTheScanIsAmbiguous) {
  g_result.converged = true;
  g_result.inlier_fraction = kMinLocalizedInlierFraction - 0.01f;
  const char* why = "";
  CHECK(judge(kScopeObjects, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("the map's layout explains less than 40 % of the scan at this pose", why);
  CHECK(g_result.ambiguity == AmbiguityReason::kLayoutFloor);
  g_result.inlier_fraction = kMinLocalizedInlierFraction;
  CHECK(judge(kScopeObjects) == PlaceAnswer::kLocalized);
}

TEST(PlaceAnswer, EveryVetoOfTheTableHasAReasonAndEveryReasonIsDistinct) {
  for (std::size_t i = 0; i < kPostFilterStepCount; ++i) {
    const PostFilterStep& s = kPostFilterSteps[i];
    if (s.kind == StepKind::kRefiner) {
      CHECK(s.refine != nullptr);
      continue;
    }
    CHECK(s.veto != nullptr);
    CHECK(s.reason != AmbiguityReason::kNone);
    const char* text = s.reason_text(g_result);
    CHECK(std::strlen(text) > 20);
    for (std::size_t j = 0; j < i; ++j) {
      if (kPostFilterSteps[j].kind == StepKind::kVeto) CHECK(kPostFilterSteps[j].reason != s.reason);
    }
  }
  // The object_pose sentence cites kObjectMisplacedMm in metres.
  const int k = find_step(Span<const PostFilterStep>(kPostFilterSteps), "object_pose");
  CHECK(k >= 0);
  STRCMP_EQUAL(
      "a recognized object is seen more than 1 m from where this pose puts it: the layout may repeat",
      kPostFilterSteps[k].reason_text(g_result));
}
