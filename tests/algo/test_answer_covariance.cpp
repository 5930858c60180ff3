// answer_covariance: the weighted covariance of the final samples in the answer node's frame, on
// sample sets small enough to compute by hand.
#include "hybridloc/algo/answer_covariance.h"

#include "hybridloc/base/math.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

Map g_map;                   // a Map is megabytes: static storage
ParticleSnapshot g_samples;  // so is a snapshot of kMaxParticles samples
constexpr double kTol = 1e-6;

void add_sample(float x_mm, float y_mm, float theta_rad, float weight, std::uint8_t node) {
  Particle& p = g_samples.particles[g_samples.count++];
  p = Particle{x_mm, y_mm, theta_rad, weight, node};
}

void check_values(const double (&expected)[9], const AnswerCovariance& c) {
  for (int i = 0; i < 9; ++i) DOUBLES_EQUAL(expected[i], c.values[i], kTol);
}

}  // namespace

// Node 1's frame is at (1000, 0) in node 0's, turned a quarter left; node 2 has no arcs.
TEST_GROUP(AnswerCovariance){void setup() override{g_map.clear();
g_samples = ParticleSnapshot{};
Point2 scan[1] = {{1000.0f, 0.0f}};
for (int i = 0; i < 3; ++i) CHECK(g_map.add_node("n", Span<const Point2>(scan, 1)) == Status::kOk);
CHECK(g_map.add_edge(0, 1, Pose2{1000.0, 0.0, kPi / 2}) == Status::kOk);
}
}
;

TEST(AnswerCovariance, WeightedMomentsOfTheSamplesInTheAnswerNode) {
  // Mean (0, 0, 0): x deviations +-100 (weight 1/4 each), y +-200, heading +-0.1 with x.
  add_sample(100.0f, 0.0f, 0.1f, 0.25f, 0);
  add_sample(-100.0f, 0.0f, -0.1f, 0.25f, 0);
  add_sample(0.0f, 200.0f, 0.0f, 0.25f, 0);
  add_sample(0.0f, -200.0f, 0.0f, 0.25f, 0);
  add_sample(5000.0f, 5000.0f, 1.0f, 0.5f, 1);  // another node's sample: ignored
  const AnswerCovariance c = answer_covariance(g_map, 0, 0, &g_samples);
  CHECK(c.valid);
  const double t = 0.5 * static_cast<double>(0.1f) * static_cast<double>(0.1f);
  const double xt = 0.5 * 100.0 * static_cast<double>(0.1f);
  const double expected[9] = {5000.0, 0.0, xt, 0.0, 20000.0, 0.0, xt, 0.0, t};
  check_values(expected, c);
}

TEST(AnswerCovariance, UnequalWeightsShiftTheMean) {
  // x = 0 (weight 3/4) and 400 (1/4): mean 100, variance 3/4 * 100^2 + 1/4 * 300^2 = 30000.
  add_sample(0.0f, 0.0f, 0.0f, 0.75f, 0);
  add_sample(400.0f, 0.0f, 0.0f, 0.25f, 0);
  const AnswerCovariance c = answer_covariance(g_map, 0, 0, &g_samples);
  CHECK(c.valid);
  const double expected[9] = {30000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  check_values(expected, c);
}

TEST(AnswerCovariance, HeadingsAcrossPiHaveTheCircularMean) {
  // pi - 0.1 and -pi + 0.1: the circular mean is pi, the deviations +-0.1 (a linear mean would be 0).
  add_sample(0.0f, 0.0f, static_cast<float>(kPi - 0.1), 0.5f, 0);
  add_sample(0.0f, 0.0f, static_cast<float>(-kPi + 0.1), 0.5f, 0);
  const AnswerCovariance c = answer_covariance(g_map, 0, 0, &g_samples);
  CHECK(c.valid);
  DOUBLES_EQUAL(0.01, c.values[8], 1e-5);
}

TEST(AnswerCovariance, HandedOverSamplesAreCarriedIntoTheAnswerNode) {
  // x +-100 in node 1 is y +-100 in node 0 (node 1 is turned a quarter): the variance moves to y.
  add_sample(100.0f, 0.0f, 0.0f, 0.5f, 1);
  add_sample(-100.0f, 0.0f, 0.0f, 0.5f, 1);
  const AnswerCovariance c = answer_covariance(g_map, 0, 1, &g_samples);
  CHECK(c.valid);
  const double expected[9] = {0.0, 0.0, 0.0, 0.0, 10000.0, 0.0, 0.0, 0.0, 0.0};
  check_values(expected, c);
  // Not carried (sample node = answer node 1): the variance stays in x.
  const AnswerCovariance own = answer_covariance(g_map, 1, 1, &g_samples);
  DOUBLES_EQUAL(10000.0, own.values[0], kTol);
  DOUBLES_EQUAL(0.0, own.values[4], kTol);
}

TEST(AnswerCovariance, NoSamplesIsNotValid) {
  const AnswerCovariance none = answer_covariance(g_map, 0, 0, nullptr);  // none written
  CHECK_FALSE(none.valid);
  add_sample(100.0f, 0.0f, 0.0f, 0.5f, 1);
  CHECK_FALSE(answer_covariance(g_map, 0, 0, &g_samples).valid);  // none in the sample node
  add_sample(100.0f, 0.0f, 0.0f, 0.0f, 0);
  CHECK_FALSE(answer_covariance(g_map, 0, 0, &g_samples).valid);  // zero weight
  add_sample(100.0f, 0.0f, 0.0f, 0.5f, 2);
  CHECK_FALSE(answer_covariance(g_map, 0, 2, &g_samples).valid);  // node 2 has no arcs to node 0
  const AnswerCovariance c = answer_covariance(g_map, 0, 0, &g_samples);
  for (double v : c.values) DOUBLES_EQUAL(0.0, v, 0.0);
}
