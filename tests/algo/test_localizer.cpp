#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/ablation.h"
#include "hybridloc/algo/place_answer.h"

#include <cmath>
#include <limits>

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
ParticleSnapshot g_snapshots[4];
const Pose2 kTruth{500.0, 300.0, deg_to_rad(40.0)};

// The robot at `pose` in `node`'s room: its scan and 300 clutter features, none of an object.
void clutter_only(int node, const Pose2& pose, Observation* obs) {
  test::make_synthetic_observation(g_map, node, pose, 99, 300, obs);
  const std::size_t object_features = obs->features.size() - 300;
  for (std::size_t i = 0; i < 300; ++i) obs->features[i] = obs->features[object_features + i];
  CHECK(obs->features.resize_down(300) == Status::kOk);
}
}  // namespace

TEST_GROUP(Localizer){void setup() override{CHECK(test::build_synthetic_map(&g_map, 11) == Status::kOk);
test::make_synthetic_observation(g_map, 0, kTruth, 12, 150, &g_obs);
}
}
;

TEST(Localizer, FindsTheRightNodeAndPoseInTheSyntheticWorld) {
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  LONGS_EQUAL(0, g_result.node);
  DOUBLES_EQUAL(kTruth.x_mm, g_result.pose.x_mm, 30.0);
  DOUBLES_EQUAL(kTruth.y_mm, g_result.pose.y_mm, 30.0);
  DOUBLES_EQUAL(0.0, rad_to_deg(wrap_angle_rad(g_result.pose.theta_rad - kTruth.theta_rad)), 1.0);
  // Node 0 is a candidate with all four of its objects; its coarse pose is near the truth.
  bool found = false;
  for (const CandidateReport& c : g_result.candidates) {
    if (c.node != 0) continue;
    found = true;
    CHECK(c.candidate);
    LONGS_EQUAL(4, c.common_objects.size());
    CHECK(c.coarse_status == Status::kOk);
    DOUBLES_EQUAL(kTruth.x_mm, c.coarse.x_mm, 50.0);
    DOUBLES_EQUAL(kTruth.y_mm, c.coarse.y_mm, 50.0);
    DOUBLES_EQUAL(40.0, rad_to_deg(c.coarse.yaw_rad), 2.0);
  }
  CHECK(found);
}

TEST(Localizer, PaperVariantAlsoFindsTheNode) {
  LocalizerConfig cfg;
  cfg.fine.variant = FineVariant::kPaper;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  LONGS_EQUAL(0, g_result.node);
  DOUBLES_EQUAL(kTruth.x_mm, g_result.pose.x_mm, 100.0);
  DOUBLES_EQUAL(kTruth.y_mm, g_result.pose.y_mm, 100.0);
}

TEST(Localizer, SameSeedSameResult) {
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  const Pose2 first = g_result.pose;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  DOUBLES_EQUAL(first.x_mm, g_result.pose.x_mm, 0.0);
  DOUBLES_EQUAL(first.theta_rad, g_result.pose.theta_rad, 0.0);
}

TEST(Localizer, FullLocalizationAllocatesNothing) {
  LocalizerConfig cfg;
  // Warm up once (nothing lazy should exist, but measure the steady state too).
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(g_snapshots, 4), &g_result) ==
        Status::kOk);
  for (FineVariant v : {FineVariant::kDefault, FineVariant::kPaper}) {
    cfg.fine.variant = v;
    test::HeapGuard guard;
    const Status s =
        g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(g_snapshots, 4), &g_result);
    const std::size_t allocations = guard.stop();
    CHECK(s == Status::kOk);
    LONGS_EQUAL(0, allocations);
  }
  CHECK(g_result.snapshots_written >= 1);
}

TEST(Localizer, TheAnswerCarriesTheCovarianceOfItsFinalSamples) {
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(g_snapshots, 4), &g_result) ==
        Status::kOk);
  CHECK(g_result.covariance.valid);
  const std::size_t last = g_result.snapshots_written - 1;
  const AnswerCovariance expected = answer_covariance(
      g_map, g_result.node, g_result.handed_over ? g_result.filter_node : g_result.node, &g_snapshots[last]);
  for (int i = 0; i < 9; ++i) DOUBLES_EQUAL(expected.values[i], g_result.covariance.values[i], 0.0);
  // A converged cloud: a few mm in x and y, well under a degree in heading.
  CHECK(g_result.covariance.values[0] > 0.0 && g_result.covariance.values[0] < 400.0);
  CHECK(g_result.covariance.values[4] > 0.0 && g_result.covariance.values[4] < 400.0);
  CHECK(g_result.covariance.values[8] > 0.0 && g_result.covariance.values[8] < deg_to_rad(1.0) * deg_to_rad(1.0));
  // Without a snapshot buffer there are no samples to judge by.
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK_FALSE(g_result.covariance.valid);
}

TEST(Localizer, AResultReusedForAFailedCallKeepsNothingOfThePreviousAnswer) {
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  // As if the previous answer had been handed over from another node.
  g_result.handed_over = true;
  g_result.filter_node = 3;
  // ... and had been ambiguous for every reason there is.
  g_result.ambiguity = AmbiguityReason::kLookAlike;
  g_result.answer = PlaceAnswer::kAmbiguous;
  g_result.decided_by = &kPostFilterSteps[0];
  g_result.reason = "a reason";
  g_result.has_other_place = true;
  g_result.other_place = 2;
  CHECK(g_result.trace.push_back(StepTrace{}) == Status::kOk);
  g_obs.scan_mm.clear();
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kEmptyInput);
  CHECK_FALSE(g_result.handed_over);
  LONGS_EQUAL(0, g_result.filter_node);
  LONGS_EQUAL(0, g_result.candidates.size());
  LONGS_EQUAL(0, g_result.recognized.size());
  CHECK_FALSE(g_result.converged);
  DOUBLES_EQUAL(0.0, g_result.confidence, 0.0);
  CHECK(g_result.ambiguity == AmbiguityReason::kNone);
  CHECK(g_result.answer == PlaceAnswer::kLocalized);
  CHECK(g_result.decided_by == nullptr);
  STRCMP_EQUAL("", g_result.reason);
  CHECK_FALSE(g_result.has_other_place);
  LONGS_EQUAL(0, g_result.trace.size());
  DOUBLES_EQUAL(0.0, g_result.measured_by("look_alike"), 0.0);
}

TEST(Localizer, EmptyMapIsAnError) {
  static Map empty;
  empty.clear();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(empty, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kNoNodes);
  CHECK(g_result.status == Status::kNoNodes);
}

TEST(Localizer, UnfinalizedMapIsAnError) {
  static Map m;
  m.clear();
  Point2 p{1000.0f, 0.0f};
  CHECK(m.add_node("n", Span<const Point2>(&p, 1)) == Status::kOk);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(m, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kMapNotFinalized);
}

TEST(Localizer, EmptyScanIsAnError) {
  g_obs.scan_mm.clear();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kEmptyInput);
}

TEST(Localizer, NoFeaturesIsAnError) {
  g_obs.features.clear();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kEmptyInput);
}

TEST(Localizer, NanInScanIsAnError) {
  g_obs.scan_mm[3].x_mm = std::numeric_limits<float>::quiet_NaN();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kNonFiniteInput);
}

TEST(Localizer, NanInFeatureIsAnError) {
  g_obs.features[0].position_mm.z_mm = std::numeric_limits<float>::infinity();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kNonFiniteInput);
}

TEST(Localizer, MoreFeaturesThanCapacityIsAnError) {
  while (g_obs.features.push_back(g_obs.features[0]) == Status::kOk) {
  }
  CHECK(g_obs.features.overflow_count() > 0);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kCapacityExceeded);
}

TEST(Localizer, OnlyClutterGivesNoCandidates) {
  static Observation clutter;
  clutter_only(0, kTruth, &clutter);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, clutter, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kNoCandidates);
}

TEST(Localizer, NothingRecognizedGetsTheLasersGuessAsAnAmbiguousAnswer) {
  static Observation clutter;
  clutter_only(1, Pose2{-1200.0, 600.0, deg_to_rad(25.0)}, &clutter);
  LocalizerConfig cfg;
  Localizer::Fallback fallback = Localizer::Fallback::kNone;
  CHECK(g_localizer.localize_with_fallback(g_map, clutter, cfg, Span<ParticleSnapshot>(), &g_result,
                                           &fallback) == Status::kOk);
  CHECK(fallback == Localizer::Fallback::kNothingRecognized);
  CHECK(g_result.fallback == Fallback::kNothingRecognized);
  CHECK(g_result.replaced_by("laser_guess"));
  CHECK(g_result.ambiguity == AmbiguityReason::kNothingRecognized);
  LONGS_EQUAL(1, g_result.node);  // room 1's layout is its own
  const char* why = nullptr;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("no object recognized well enough for a pose: the place is the laser's best guess", why);
  CHECK(ablate("laser_guess", &cfg));  // no place named
  CHECK(g_localizer.localize_with_fallback(g_map, clutter, cfg, Span<ParticleSnapshot>(), &g_result,
                                           &fallback) == Status::kNoCandidates);
  CHECK(fallback == Localizer::Fallback::kNone);
}

TEST(Localizer, ARoomNotInTheMapAnswersNotLocalized) {
  // Unrecognizable: the camera sees only clutter and the lasers a round room of 4 m radius, which
  // none of the map's rectangular rooms resembles.
  static Observation unmapped;
  clutter_only(1, Pose2{-1200.0, 600.0, deg_to_rad(25.0)}, &unmapped);
  unmapped.scan_mm.clear();
  for (int i = 0; i < 720; ++i) {
    const double a = deg_to_rad(0.5 * i);
    CHECK(unmapped.scan_mm.push_back(Point2{static_cast<float>(4000.0 * std::cos(a)),
                                            static_cast<float>(4000.0 * std::sin(a))}) == Status::kOk);
  }
  LocalizerConfig cfg;
  Localizer::Fallback fallback = Localizer::Fallback::kNone;
  CHECK(g_localizer.localize_with_fallback(g_map, unmapped, cfg, Span<ParticleSnapshot>(), &g_result,
                                           &fallback) == Status::kOk);
  CHECK(fallback == Localizer::Fallback::kNothingRecognized);
  CHECK(g_result.best_fit_inliers < kUnmappedMaxInlierFraction);
  const char* why = nullptr;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kNotLocalized);
  STRCMP_EQUAL(
      "no object recognized, and no layout of the map explains 25 % of the scan: the place is not in the map",
      why);
  // The camera down (no feature at all): the laser alone says the same.
  unmapped.features.clear();
  CHECK(g_localizer.localize_with_fallback(g_map, unmapped, cfg, Span<ParticleSnapshot>(), &g_result,
                                           &fallback) == Status::kOk);
  CHECK(fallback == Localizer::Fallback::kNoFeatures);
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kNotLocalized);
  STRCMP_EQUAL("laser only, and no layout of the map explains 25 % of the scan: the place is not in the map",
               why);
}

TEST(Localizer, LaserOnlyFindsARoomWhoseLayoutIsItsOwn) {
  // Room 1 (6 x 3 m) has no twin; rooms 0 and 2 share a layout.
  const Pose2 truth{-1200.0, 600.0, deg_to_rad(25.0)};
  test::make_synthetic_observation(g_map, 1, truth, 13, 0, &g_obs);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize_laser_only(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kOk);
  CHECK(g_result.laser_only);
  LONGS_EQUAL(1, g_result.node);
  CHECK(g_result.runner_up_ratio < 0.9f);
  LONGS_EQUAL(3, g_result.candidates.size());  // every node competed
  test::HeapGuard guard;
  const Status s = g_localizer.localize_laser_only(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
}

TEST(Localizer, LaserOnlyInALookAlikeRoomReportsTheRunnerUpAsGoodAsTheWinner) {
  test::make_synthetic_observation(g_map, 0, kTruth, 14, 0, &g_obs);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize_laser_only(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kOk);
  CHECK(g_result.node == 0 || g_result.node == 2);
  CHECK(g_result.runner_up_ratio > 0.9f);
}

TEST(Localizer, LaserOnlyNeedsAScan) {
  g_obs.scan_mm.clear();
  LocalizerConfig cfg;
  CHECK(g_localizer.localize_laser_only(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) ==
        Status::kEmptyInput);
  CHECK(g_result.laser_only);
}

TEST(Localizer, AnObjectSeenAwayFromWhereTheAnswerPutsItMakesTheAnswerAmbiguous) {
  // The camera sees room 0's objects from kTruth, but the lasers' scan is the one 1.2 m to the west:
  // the laser fits the scan there, and every object is seen 1.2 m from where that pose puts it (as
  // where a layout repeats beyond a table: the laser's place is not the objects').
  static Observation moved;
  static Observation scan;
  test::make_synthetic_observation(g_map, 0, kTruth, 12, 150, &moved);
  const Pose2 west{kTruth.x_mm - 1200.0, kTruth.y_mm, kTruth.theta_rad};
  test::make_synthetic_observation(g_map, 0, west, 13, 0, &scan);
  CHECK(moved.scan_mm.assign(scan.scan_mm.span()) == Status::kOk);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, moved, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK(g_result.converged);
  LONGS_EQUAL(0, g_result.node);
  DOUBLES_EQUAL(west.x_mm, g_result.pose.x_mm, 50.0);  // the laser's place
  CHECK(g_result.flagged_by("object_pose"));
  CHECK(g_result.ambiguity == AmbiguityReason::kObjectMisplaced);
  const char* why = nullptr;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL(
      "a recognized object is seen more than 1 m from where this pose puts it: the layout may repeat", why);
  // Seen where the answer puts them (the usual case), the objects let it stand.
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK_FALSE(g_result.flagged_by("object_pose"));
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kLocalized);
  // Off, the laser's place is localized.
  CHECK(ablate("object_pose", &cfg));
  CHECK(g_localizer.localize(g_map, moved, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK_FALSE(g_result.flagged_by("object_pose"));
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kLocalized);
}
