// The post-filter table (post_filter.h): a new veto is one row and one function; the objects' choice
// on its own; which rows are on.
#include "hybridloc/algo/post_filter.h"

#include <cmath>
#include <cstring>

#include "hybridloc/algo/ablation.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/place_answer.h"
#include "support/heap_guard.h"
#include "support/synthetic_scene.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
Map g_map;
Localizer g_localizer;
Observation g_obs;
LocalizationResult g_result;
RecognitionResult g_rec;
FinePoseEstimator g_fine;
LocalPoseSearch g_search;
StaticVector<FineSeed, kMaxFineSeeds> g_seeds;
StaticVector<FineSeed, 2 * kMaxFineSeeds> g_places;
const Pose2 kTruth{500.0, 300.0, deg_to_rad(40.0)};

// A veto added by a test: it fires on every converged answer, and counts its calls.
int g_test_veto_calls = 0;
bool veto_always(StepContext&, const LocalizationResult& answer, VetoFinding* f) {
  ++g_test_veto_calls;
  f->has_other = true;
  f->other_node = 1;
  f->measure = 0.5f;
  return answer.converged;
}
const char* always_reason(const LocalizationResult&) {
  return "a test veto fired";
}
// The built-in table and one row more.
PostFilterStep g_table[kPostFilterStepCount + 1];
}  // namespace

TEST_GROUP(PostFilter){void setup() override{CHECK(test::build_synthetic_map(&g_map, 11) == Status::kOk);
test::make_synthetic_observation(g_map, 0, kTruth, 12, 150, &g_obs);
g_test_veto_calls = 0;
}
}
;

TEST(PostFilter, ANewVetoIsOneRowAndOneFunctionAndNamesItselfInTheAnswerAndTheAblationList) {
  for (std::size_t i = 0; i < kPostFilterStepCount; ++i) g_table[i] = kPostFilterSteps[i];
  g_table[kPostFilterStepCount] = {"test_veto",
                                   StepKind::kVeto,
                                   StepDefault::kOn,
                                   kScopeAnyAnswer | kScopeConverged,
                                   nullptr,
                                   veto_always,
                                   AmbiguityReason::kOther,
                                   PlaceAnswer::kAmbiguous,
                                   always_reason,
                                   "a converged answer is localized even where the test veto fires"};
  LocalizerConfig cfg;
  cfg.steps = Span<const PostFilterStep>(g_table);
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  LONGS_EQUAL(0, g_result.node);  // the answer is the same, only judged otherwise
  LONGS_EQUAL(1, g_test_veto_calls);
  const char* why = nullptr;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("a test veto fired", why);
  STRCMP_EQUAL("test_veto", g_result.decided_by->name);
  CHECK(g_result.ambiguity == AmbiguityReason::kOther);
  CHECK(g_result.has_other_place);
  LONGS_EQUAL(1, g_result.other_place);
  CHECK(g_result.flagged_by("test_veto"));
  DOUBLES_EQUAL(0.5, g_result.measured_by("test_veto"), 1e-6);
  // In the ablation list of that table, last, and switched off by its name.
  const std::size_t n = ablation_count(cfg.steps);
  LONGS_EQUAL(ablation_count() + 1, n);
  STRCMP_EQUAL("test_veto", ablation_at(n - 1, cfg.steps).name);
  CHECK(ablate("test_veto", &cfg));
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  LONGS_EQUAL(1, g_test_veto_calls);  // not run
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  CHECK(g_result.traced("test_veto") == nullptr);
}

TEST(PostFilter, TheDefaultTableLocalizesAClearAnswerAndTracesEveryStepThatRan) {
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  CHECK(g_result.ambiguity == AmbiguityReason::kNone);
  CHECK(g_result.decided_by == nullptr);
  // Refiners and vetoes of the objects' answer ran; the laser-only ones did not.
  CHECK(g_result.traced("region_handoff") != nullptr);
  CHECK(g_result.traced("object_choice") != nullptr);
  CHECK(g_result.traced("look_alike") != nullptr);
  CHECK(g_result.traced("unseen") != nullptr);
  CHECK(g_result.traced("runner_up") == nullptr);
  CHECK(g_result.traced("unmapped") == nullptr);
  CHECK(g_result.traced("laser_guess") == nullptr);
  CHECK_FALSE(g_result.replaced_by("object_choice"));
  for (const StepTrace& t : g_result.trace) CHECK(t.outcome != StepOutcome::kFlagged);
}

TEST(PostFilter, ARowIsSwitchedByNameAndAnAlwaysRowCannotBe) {
  LocalizerConfig cfg;
  CHECK(step_on(cfg, "look_alike"));
  CHECK(set_step(&cfg, "look_alike", false));
  CHECK_FALSE(step_on(cfg, "look_alike"));
  CHECK(set_step(&cfg, "look_alike", true));
  CHECK(step_on(cfg, "look_alike"));
  CHECK_FALSE(set_step(&cfg, "not_converged", false));  // part of what `localized` means
  CHECK(step_on(cfg, "not_converged"));
  CHECK_FALSE(ablate("not_converged", &cfg));
  CHECK_FALSE(set_step(&cfg, "no_such_step", false));
  CHECK_FALSE(step_on(cfg, "no_such_step"));
  // The ablation list: the fine pose's switches, then the rows that can be switched off, in order.
  STRCMP_EQUAL("object_evidence", ablation_at(0).name);
  for (std::size_t i = 0; i < ablation_count(); ++i) {
    LocalizerConfig c;
    CHECK_TEXT(ablate(ablation_at(i).name, &c), ablation_at(i).name);
    CHECK(std::strlen(ablation_at(i).what) > 20);
  }
}

TEST(PostFilter, ObjectsUniqueToTheRobotsRoomChooseItOverALookAlikeAnswer) {
  // Rooms 0 and 2 share a layout. The robot is in room 2 and sees its objects; the answer handed to
  // the step says room 0 at the same place of its own frame (as the laser alone could): the objects
  // put it back in room 2.
  test::make_synthetic_observation(g_map, 2, kTruth, 21, 150, &g_obs);
  LocalizerConfig cfg;
  CHECK(g_localizer.recognize(g_map, g_obs, cfg, &g_rec) == Status::kOk);
  LocalizationResult& answer = g_result;
  answer = LocalizationResult();
  CHECK(g_localizer.coarse(g_map, g_obs, cfg, g_rec, &answer, g_seeds) == Status::kOk);
  CHECK(g_localizer.fine(g_map, g_obs, cfg, g_seeds.span(), Span<ParticleSnapshot>(), &answer) ==
        Status::kOk);
  CHECK(answer.converged);
  LONGS_EQUAL(2, answer.node);
  answer.node = 0;
  answer.filter_node = 0;
  const std::uint16_t iterations = answer.iterations;
  StepContext ctx{g_map,  g_obs,    cfg,         g_rec,   g_seeds.span(), Span<ParticleSnapshot>(),
                  g_fine, g_search, g_localizer, g_places};
  test::HeapGuard guard;
  const bool chosen = choose_by_objects(ctx, &answer);
  LONGS_EQUAL(0, guard.stop());
  CHECK_TRUE(chosen);
  LONGS_EQUAL(2, answer.node);
  DOUBLES_EQUAL(kTruth.x_mm, answer.pose.x_mm, 30.0);
  DOUBLES_EQUAL(kTruth.y_mm, answer.pose.y_mm, 30.0);
  CHECK(answer.iterations > iterations);  // the filter's and the choice's own
  // Given the right answer, the objects have nothing to choose.
  CHECK_FALSE(choose_by_objects(ctx, &answer));
}
