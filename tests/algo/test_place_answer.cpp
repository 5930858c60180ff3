// classify_answer: the three answers from a localizer result, with their reasons.
#include <cstring>

#include "hybridloc/algo/place_answer.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
LocalizationResult g_result;
}

TEST_GROUP(PlaceAnswer){void setup() override{g_result = LocalizationResult();
g_result.inlier_fraction = 0.8f;  // the layout explains the scan
g_result.best_fit_inliers = 0.8f;
}
}
;

TEST(PlaceAnswer, ConvergedSamplesAreLocalized) {
  g_result.converged = true;
  const char* why = "unset";
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kLocalized);
  STRCMP_EQUAL("", why);
  STRCMP_EQUAL("localized", place_answer_name(PlaceAnswer::kLocalized));
}

TEST(PlaceAnswer, SamplesThatDidNotConvergeAreAmbiguous) {
  g_result.converged = false;
  const char* why = "";
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("the samples did not converge into one place", why);
}

TEST(PlaceAnswer, ALookAlikeLayoutMakesALaserOnlyAnswerAmbiguous) {
  g_result.converged = true;
  g_result.laser_only = true;
  g_result.runner_up_ratio = kLaserOnlyMaxRunnerUpRatio + 0.01f;
  const char* why = "";
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "another place's layout") != nullptr);
  g_result.runner_up_ratio = kLaserOnlyMaxRunnerUpRatio - 0.01f;
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  // After localize() (not laser only) the ratio is not looked at.
  g_result.laser_only = false;
  g_result.runner_up_ratio = 1.0f;
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
}

TEST(PlaceAnswer, ALaserOnlyAnswerThatNoLayoutExplainsIsNotLocalized) {
  g_result.converged = false;
  g_result.laser_only = true;
  g_result.nothing_recognized = true;
  g_result.best_fit_inliers = kUnmappedMaxInlierFraction - 0.01f;
  const char* why = "";
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kNotLocalized);
  CHECK(std::strstr(why, "not in the map") != nullptr);
  g_result.best_fit_inliers = kUnmappedMaxInlierFraction + 0.01f;  // the laser's guess stands, ambiguous
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  STRCMP_EQUAL("no object recognized well enough for a pose: the place is the laser's best guess", why);
  // After localize() (objects recognized) the laser-only fit is not looked at.
  g_result.laser_only = false;
  g_result.nothing_recognized = false;
  g_result.converged = true;
  g_result.best_fit_inliers = 0.0f;
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
}

TEST(PlaceAnswer, ARefusedLocalizationIsNotLocalizedWithTheStatusAsReason) {
  g_result.converged = true;  // stale from an earlier call: the status decides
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
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "40 %") != nullptr);
  g_result.inlier_fraction = kMinLocalizedInlierFraction;
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
}

TEST(PlaceAnswer, ObjectsElsewhereTwinsAndLookAlikesAreAmbiguousEachWithItsReason) {
  g_result.converged = true;
  const char* why = "";
  g_result.objects_elsewhere = true;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "objects unique to another place") != nullptr);
  g_result.objects_elsewhere = false;
  g_result.only_twins = true;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "twin") != nullptr);
  g_result.only_twins = false;
  g_result.look_alike = true;
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "no recognized object tells them apart") != nullptr);
}
