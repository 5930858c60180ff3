// Objects decide where layouts are alike. The filter's per-node factors (object_evidence) count the
// recognized labels each candidate holds, so a label two places hold (a twin) raises both alike; the
// checks' factors (unique_object_factors) count only objects no other candidate shares; and in the
// synthetic world's look-alike rooms 0 and 2 the robot is placed in the room whose objects it sees.
#include <cmath>
#include <cstring>

#include "hybridloc/algo/ablation.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/place_answer.h"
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

std::uint16_t object_labelled(const char* label, std::uint16_t node) {
  for (std::size_t i = 0; i < g_map.object_count(); ++i) {
    if (g_map.object(i).node == node && std::strcmp(g_map.object(i).label.text, label) == 0)
      return static_cast<std::uint16_t>(i);
  }
  FAIL("no such object");
  return 0;
}

void add_node(std::uint16_t node, std::initializer_list<std::uint16_t> objects) {
  NodeRecognition nr;
  nr.node = node;
  for (std::uint16_t o : objects) CHECK(nr.common_objects.push_back(o) == Status::kOk);
  CHECK(g_rec.nodes.push_back(nr) == Status::kOk);
}
}  // namespace

TEST_GROUP(ObjectEvidence){void setup() override{CHECK(test::build_synthetic_map(&g_map, 11) == Status::kOk);
g_rec = RecognitionResult();
}
}
;

TEST(ObjectEvidence, EachLabelANodeHoldsMultipliesItsWeightOverTheNodeHoldingFewest) {
  add_node(0, {object_labelled("B0", 0)});
  add_node(2, {object_labelled("B2", 2), object_labelled("D2", 2)});
  const FineSeed seeds[] = {{0, Pose2{}}, {2, Pose2{}}};
  float f[kMaxNodes];
  object_factors(g_map, g_rec, Span<const FineSeed>(seeds, 2), 0.7f, f);
  DOUBLES_EQUAL(1.0, f[0], 1e-6);
  DOUBLES_EQUAL(std::exp(0.7), f[2], 1e-5);
  DOUBLES_EQUAL(1.0, f[1], 0.0);  // not a seed
}

TEST(ObjectEvidence, ALabelTwoPlacesHoldRaisesBothAlike) {
  // The same label recognized in both candidates (one object seen from two nodes, or two objects
  // alike) raises both: only D0, node 0's own, tells them apart.
  const std::uint16_t shared = object_labelled("B0", 0);
  add_node(0, {shared, object_labelled("D0", 0)});
  add_node(2, {shared});
  const FineSeed seeds[] = {{0, Pose2{}}, {2, Pose2{}}};
  float f[kMaxNodes];
  object_factors(g_map, g_rec, Span<const FineSeed>(seeds, 2), 0.7f, f);
  DOUBLES_EQUAL(std::exp(0.7), f[0], 1e-5);
  DOUBLES_EQUAL(1.0, f[2], 1e-6);
  // A third place that holds none of the labels falls behind both.
  const FineSeed three[] = {{0, Pose2{}}, {1, Pose2{}}, {2, Pose2{}}};
  object_factors(g_map, g_rec, Span<const FineSeed>(three, 3), 0.7f, f);
  DOUBLES_EQUAL(std::exp(1.4), f[0], 1e-4);
  DOUBLES_EQUAL(1.0, f[1], 1e-6);
  DOUBLES_EQUAL(std::exp(0.7), f[2], 1e-5);
}

TEST(ObjectEvidence, ANodeThatIsNotACandidateNeitherGetsNorTakesEvidence) {
  const std::uint16_t b1 = object_labelled("B1", 1);
  add_node(0, {object_labelled("B0", 0)});
  add_node(1, {b1});
  const FineSeed seeds[] = {{0, Pose2{}}, {2, Pose2{}}};
  float f[kMaxNodes];
  object_factors(g_map, g_rec, Span<const FineSeed>(seeds, 2), 0.7f, f);
  DOUBLES_EQUAL(std::exp(0.7), f[0], 1e-5);  // over seed 2, which holds nothing recognized
  DOUBLES_EQUAL(1.0, f[1], 0.0);
  DOUBLES_EQUAL(1.0, f[2], 1e-6);
}

TEST(ObjectEvidence, TheChecksCountEveryRecognizedObjectWithoutATwin) {
  // One object seen from two nodes (B0, as an office's poster seen from the corridor through its door)
  // is one object at one place: evidence for both. A twin (C0 and C2, alike at two places) is for none.
  const std::uint16_t shared = object_labelled("B0", 0);
  CHECK_TRUE(g_map.has_twin(object_labelled("C0", 0)));
  CHECK_FALSE(g_map.has_twin(shared));
  add_node(0, {shared, object_labelled("D0", 0), object_labelled("C0", 0)});
  add_node(2, {shared, object_labelled("B2", 2), object_labelled("D2", 2), object_labelled("C2", 2)});
  const FineSeed seeds[] = {{0, Pose2{}}, {2, Pose2{}}};
  float f[kMaxNodes];
  unique_object_factors(g_map, g_rec, Span<const FineSeed>(seeds, 2), 0.7f, f);
  DOUBLES_EQUAL(std::exp(1.4), f[0], 1e-4);  // B0, D0
  DOUBLES_EQUAL(std::exp(2.1), f[2], 1e-4);  // B0, B2, D2
  DOUBLES_EQUAL(1.0, f[1], 0.0);
}

TEST(ObjectEvidence, LookAlikeRoomsAreToldApartByTheirObjects) {
  // Rooms 0 and 2 have the same layout; the robot stands in room 2 at poses where both rooms'
  // layouts fit the scan alike. It must end in room 2 at every one.
  const Pose2 poses[] = {{500.0, 300.0, deg_to_rad(40.0)},    {-800.0, 600.0, deg_to_rad(-30.0)},
                         {1200.0, -700.0, deg_to_rad(170.0)}, {0.0, 0.0, deg_to_rad(90.0)},
                         {-300.0, -900.0, deg_to_rad(10.0)},  {900.0, 800.0, deg_to_rad(-120.0)}};
  LocalizerConfig cfg;
  int right = 0;
  for (std::size_t i = 0; i < sizeof poses / sizeof poses[0]; ++i) {
    test::make_synthetic_observation(g_map, 2, poses[i], 100 + i, 150, &g_obs);
    CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
    if (g_result.node == 2 &&
        std::hypot(g_result.pose.x_mm - poses[i].x_mm, g_result.pose.y_mm - poses[i].y_mm) < 50.0)
      ++right;
  }
  LONGS_EQUAL(6, right);
}

TEST(ObjectEvidence, TwinsAreFoundByTheirLookAndOnlyTwinsAnswerAmbiguous) {
  // C0 (room 0) and C2 (room 2) look the same and stand in look-alike rooms: the map knows them as
  // twins; B0 has none.
  const std::uint16_t c0 = object_labelled("C0", 0), c2 = object_labelled("C2", 2);
  CHECK(g_map.has_twin(c0));
  CHECK(g_map.has_twin(c2));
  CHECK(!g_map.has_twin(object_labelled("B0", 0)));
  // The robot in room 2 sees only C2 (the first 30 features of its room's observation): nothing
  // tells room 2 from room 0, whatever the laser says.
  const Pose2 pose{500.0, 300.0, deg_to_rad(40.0)};
  test::make_synthetic_observation(g_map, 2, pose, 7, 0, &g_obs);
  CHECK(g_obs.features.resize_down(30) == Status::kOk);
  LocalizerConfig cfg;
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK(g_result.flagged_by("twins"));
  CHECK(g_result.ambiguity == AmbiguityReason::kOnlyTwins);
  const char* why = "";
  CHECK(classify_answer(Status::kOk, g_result, &why) == PlaceAnswer::kAmbiguous);
  CHECK(std::strstr(why, "twin") != nullptr);
  // Seeing all of room 2's objects, the same place is localized in room 2.
  test::make_synthetic_observation(g_map, 2, pose, 7, 0, &g_obs);
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK(!g_result.flagged_by("twins"));
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  LONGS_EQUAL(2, g_result.node);
  // Twins off (--fine-ablate twins): here the twin stands elsewhere in its look-alike room, so the
  // laser tells the rooms apart (the look-alike check's ratio: measured 0.218) and room 2 is
  // localized. The twin check is the cautious one: in offices the twins stand alike too.
  CHECK(ablate("twins", &cfg));
  test::make_synthetic_observation(g_map, 2, pose, 7, 0, &g_obs);
  CHECK(g_obs.features.resize_down(30) == Status::kOk);
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  CHECK(!g_result.flagged_by("twins"));
  CHECK(!g_result.flagged_by("look_alike"));
  CHECK(g_result.measured_by("look_alike") > 0.0f && g_result.measured_by("look_alike") < 0.5f);
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  LONGS_EQUAL(2, g_result.node);
}
