#include <cmath>
#include <limits>

#include "hybridloc/algo/recognition.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

float vicinity(const Point3* scene, const Point3* node, std::size_t n, Status* status = nullptr) {
  float p = -1.0f;
  const Status s = vicinity_probability(Span<const Point3>(scene, n), Span<const Point3>(node, n),
                                        RecognitionConfig(), &p);
  if (status != nullptr) *status = s;
  return p;
}

}  // namespace

TEST_GROUP(Vicinity){};

TEST(Vicinity, HandComputedThreeObjects) {
  // Scene: A = (2000, 0, 0), B = (0, 2000, 0), C = (0, -2000, 0); in the node C is
  // 100 mm further out: C' = (0, -2100, 0).
  // Bearings: C -90°, A 0°, B 90°, so the cycle is C -> A -> B -> C.
  //   l_C = |C - A| = 2828.4271 vs |C' - A'| = 2900          -> 71.5729
  //   l_A = |A - B| = 2828.4271 vs 2828.4271                 -> 0
  //   l_B = |B - C| = 4000      vs 4100                      -> 100
  //   theta_C = 45°  vs atan(2000 / 2100) = 43.6028°          -> 1.3972
  //   theta_A = 90°  vs 180° - 45° - 43.6028° = 91.3972°       -> 1.3972
  //   theta_B = 45°  vs 45°                                   -> 0
  // z = 0.01 * 171.5729 + 0.05 * 2.7944 = 1.855447; lambda = exp(-3/2) = 0.2231302;
  // p = 1 / (1 + lambda z) = 0.7072105.
  const Point3 scene[3] = {{2000.0f, 0.0f, 0.0f}, {0.0f, 2000.0f, 0.0f}, {0.0f, -2000.0f, 0.0f}};
  const Point3 node[3] = {{2000.0f, 0.0f, 0.0f}, {0.0f, 2000.0f, 0.0f}, {0.0f, -2100.0f, 0.0f}};
  Status s = Status::kOk;
  DOUBLES_EQUAL(0.7072105, vicinity(scene, node, 3, &s), 1e-5);
  CHECK(s == Status::kOk);
  // The input order does not matter (the cycle comes from the bearings).
  const Point3 scene2[3] = {scene[2], scene[0], scene[1]};
  const Point3 node2[3] = {node[2], node[0], node[1]};
  DOUBLES_EQUAL(0.7072105, vicinity(scene2, node2, 3), 1e-5);
}

TEST(Vicinity, HandComputedTwoObjectsUseOnlyTheDistance) {
  // |A - B| = 1000 in the scene and 1050 in the node: z = 0.01 * 50 = 0.5 (no
  // angle for two objects), lambda = exp(-1) = 0.3678794, p = 1 / 1.1839397 = 0.8446376.
  const Point3 scene[2] = {{1000.0f, 0.0f, 0.0f}, {2000.0f, 0.0f, 0.0f}};
  const Point3 node[2] = {{1000.0f, 0.0f, 0.0f}, {2050.0f, 0.0f, 0.0f}};
  DOUBLES_EQUAL(0.8446376, vicinity(scene, node, 2), 1e-5);
}

TEST(Vicinity, SameConfigurationInAnotherFrameGivesOne) {
  // Node centroids = scene centroids rotated by 70° about z and shifted: all
  // distances and angles agree, z = 0, p = 1.
  const Point3 scene[5] = {{2500.0f, 300.0f, 800.0f},
                           {-400.0f, 2200.0f, 1500.0f},
                           {-2600.0f, -900.0f, 400.0f},
                           {800.0f, -3100.0f, 1000.0f},
                           {3000.0f, -1500.0f, 200.0f}};
  Point3 node[5];
  const double c = std::cos(deg_to_rad(70.0)), s = std::sin(deg_to_rad(70.0));
  for (int i = 0; i < 5; ++i) {
    node[i] =
        Point3{static_cast<float>(c * scene[i].x_mm - s * scene[i].y_mm - 850.0),
               static_cast<float>(s * scene[i].x_mm + c * scene[i].y_mm + 610.0), scene[i].z_mm + 15.0f};
  }
  DOUBLES_EQUAL(1.0, vicinity(scene, node, 5), 1e-5);
  DOUBLES_EQUAL(1.0, vicinity(scene, scene, 5), 1e-7);
}

TEST(Vicinity, MoreCommonObjectsWithTheSameErrorsScoreHigher) {
  // Each configuration has one object 150 mm off; lambda = exp(-n/2) shrinks
  // faster than z grows, so more agreeing objects mean a higher probability.
  const Point3 ring[5] = {{3000.0f, 0.0f, 0.0f},
                          {927.0f, 2853.0f, 0.0f},
                          {-2427.0f, 1763.0f, 0.0f},
                          {-2427.0f, -1763.0f, 0.0f},
                          {927.0f, -2853.0f, 0.0f}};
  float previous = 0.0f;
  for (std::size_t n = 3; n <= 5; ++n) {
    Point3 node[5];
    for (std::size_t i = 0; i < n; ++i) node[i] = ring[i];
    node[0].x_mm += 150.0f;
    const float p = vicinity(ring, node, n);
    CHECK(p > previous);
    CHECK(p < 1.0f);
    previous = p;
  }
}

TEST(Vicinity, OneObjectIsTooFew) {
  const Point3 one[1] = {{1000.0f, 0.0f, 0.0f}};
  Status s = Status::kOk;
  vicinity(one, one, 1, &s);
  CHECK(s == Status::kTooFewPoints);
}

TEST(Vicinity, BadInputsAreErrors) {
  const Point3 three[3] = {{1000.0f, 0.0f, 0.0f}, {0.0f, 1000.0f, 0.0f}, {-1000.0f, 0.0f, 0.0f}};
  float p = 0.0f;
  CHECK(vicinity_probability(Span<const Point3>(three, 3), Span<const Point3>(three, 2), RecognitionConfig(),
                             &p) == Status::kInvalidArgument);
  CHECK(vicinity_probability(Span<const Point3>(three, 3), Span<const Point3>(three, 3), RecognitionConfig(),
                             nullptr) == Status::kInvalidArgument);
  Point3 bad[3] = {three[0], three[1], three[2]};
  bad[1].z_mm = std::numeric_limits<float>::quiet_NaN();
  Status s = Status::kOk;
  vicinity(three, bad, 3, &s);
  CHECK(s == Status::kNonFiniteInput);
}
