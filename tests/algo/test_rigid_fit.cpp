#include "hybridloc/algo/rigid_fit.h"

#include <cmath>
#include <limits>

#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

constexpr std::size_t kMaxPoints = 400;
Point3 g_from[kMaxPoints];
Point3 g_to[kMaxPoints];

// The coarse pose of the paper's Table 2, rounded: yaw 70°, pitch -2.5°, roll 1.2°.
Pose6 table2_pose() {
  Pose6 p;
  p.x_mm = -850.0;
  p.y_mm = 610.0;
  p.z_mm = 15.0;
  p.yaw_rad = deg_to_rad(70.0);
  p.pitch_rad = deg_to_rad(-2.5);
  p.roll_rad = deg_to_rad(1.2);
  return p;
}

Point3 apply(const RigidTransform& t, const Point3& p) {
  const Eigen::Vector3d v = t.rotation * Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm) + t.translation_mm;
  return Point3{static_cast<float>(v(0)), static_cast<float>(v(1)), static_cast<float>(v(2))};
}

// n points in a room around the robot: x, y in [-3, 3] m, z in [-1, 1] m (centred on the origin).
void make_points(std::size_t n, const RigidTransform& t, double noise_mm, Rng& rng) {
  for (std::size_t i = 0; i < n; ++i) {
    g_from[i] = Point3{static_cast<float>(rng.uniform(-3000.0, 3000.0)),
                       static_cast<float>(rng.uniform(-3000.0, 3000.0)),
                       static_cast<float>(rng.uniform(-1000.0, 1000.0))};
    g_to[i] = apply(t, g_from[i]);
    g_to[i].x_mm += static_cast<float>(rng.normal(0.0, noise_mm));
    g_to[i].y_mm += static_cast<float>(rng.normal(0.0, noise_mm));
    g_to[i].z_mm += static_cast<float>(rng.normal(0.0, noise_mm));
  }
}

double det3(const Eigen::Matrix3d& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
         m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

Result<RigidTransform> fit(std::size_t n) {
  return fit_rigid(Span<const Point3>(g_from, n), Span<const Point3>(g_to, n));
}

}  // namespace

TEST_GROUP(RigidFit){};

TEST(RigidFit, RecoversExactTransformWithoutNoise) {
  Rng rng(11);
  const RigidTransform truth = transform_from_pose6(table2_pose());
  make_points(30, truth, 0.0, rng);
  test::HeapGuard guard;
  const Result<RigidTransform> r = fit(30);
  LONGS_EQUAL(0, guard.stop());
  CHECK(r.ok());
  const Pose6 p = pose6_from_transform(r.value());
  // Only float rounding of the inputs (~1e-4 mm at 3 m) separates the fit from the truth.
  DOUBLES_EQUAL(-850.0, p.x_mm, 1e-3);
  DOUBLES_EQUAL(610.0, p.y_mm, 1e-3);
  DOUBLES_EQUAL(15.0, p.z_mm, 1e-3);
  DOUBLES_EQUAL(deg_to_rad(70.0), p.yaw_rad, 1e-6);
  DOUBLES_EQUAL(deg_to_rad(-2.5), p.pitch_rad, 1e-6);
  DOUBLES_EQUAL(deg_to_rad(1.2), p.roll_rad, 1e-6);
}

TEST(RigidFit, RecoversTransformWithinNoiseBounds) {
  // 300 points, 10 mm Gaussian noise per axis. Rotation error per axis is about
  // sigma / (sqrt(n) * perpendicular spread) = 10 / (sqrt(300) * ~2000) = 3e-4 rad
  // (0.017°); the translation error is about sigma / sqrt(n) = 0.6 mm per axis
  // (the points are centred on the origin, so rotation errors add little).
  // Bounds are four of those standard errors.
  Rng rng(12);
  const RigidTransform truth = transform_from_pose6(table2_pose());
  make_points(300, truth, 10.0, rng);
  const Result<RigidTransform> r = fit(300);
  CHECK(r.ok());
  const Pose6 p = pose6_from_transform(r.value());
  DOUBLES_EQUAL(-850.0, p.x_mm, 2.4);
  DOUBLES_EQUAL(610.0, p.y_mm, 2.4);
  DOUBLES_EQUAL(15.0, p.z_mm, 2.4);
  DOUBLES_EQUAL(70.0, rad_to_deg(p.yaw_rad), 0.07);
  DOUBLES_EQUAL(-2.5, rad_to_deg(p.pitch_rad), 0.07);
  DOUBLES_EQUAL(1.2, rad_to_deg(p.roll_rad), 0.07);
}

TEST(RigidFit, CoplanarPointsGiveARotationNotAReflection) {
  // Coplanar points make one singular value of the cross-covariance zero, the
  // case where V U^T can come out as a reflection without the determinant fix.
  Rng rng(13);
  const RigidTransform truth = transform_from_pose6(table2_pose());
  for (std::size_t i = 0; i < 20; ++i) {
    g_from[i] = Point3{static_cast<float>(rng.uniform(-2000.0, 2000.0)),
                       static_cast<float>(rng.uniform(-2000.0, 2000.0)), 500.0f};
    g_to[i] = apply(truth, g_from[i]);
  }
  const Result<RigidTransform> r = fit(20);
  CHECK(r.ok());
  DOUBLES_EQUAL(1.0, det3(r.value().rotation), 1e-9);
  CHECK((r.value().rotation - truth.rotation).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((r.value().translation_mm - truth.translation_mm).cwiseAbs().maxCoeff() < 1e-3);
}

TEST(RigidFit, MirroredPointsStillGiveAProperRotation) {
  // A mirror image cannot be fitted by a rotation; the result must still be one.
  Rng rng(14);
  for (std::size_t i = 0; i < 20; ++i) {
    g_from[i] = Point3{static_cast<float>(rng.uniform(-2000.0, 2000.0)),
                       static_cast<float>(rng.uniform(-2000.0, 2000.0)),
                       static_cast<float>(rng.uniform(-2000.0, 2000.0))};
    g_to[i] = Point3{g_from[i].x_mm, g_from[i].y_mm, -g_from[i].z_mm};
  }
  const Result<RigidTransform> r = fit(20);
  CHECK(r.ok());
  DOUBLES_EQUAL(1.0, det3(r.value().rotation), 1e-9);
}

TEST(RigidFit, ZyxAnglesHaveTheDocumentedMeaning) {
  // Pure yaw +90° turns the robot's x axis into the node's y axis.
  Pose6 yaw;
  yaw.yaw_rad = kPi / 2;
  const Point3 x_axis = apply(transform_from_pose6(yaw), Point3{1000.0f, 0.0f, 0.0f});
  DOUBLES_EQUAL(0.0, x_axis.x_mm, 1e-3);
  DOUBLES_EQUAL(1000.0, x_axis.y_mm, 1e-3);
  // Pure pitch +30° tilts x down: Ry maps (1, 0, 0) to (cos, 0, -sin).
  Pose6 pitch;
  pitch.pitch_rad = deg_to_rad(30.0);
  const Point3 tilted = apply(transform_from_pose6(pitch), Point3{1000.0f, 0.0f, 0.0f});
  DOUBLES_EQUAL(866.0254, tilted.x_mm, 1e-3);
  DOUBLES_EQUAL(-500.0, tilted.z_mm, 1e-3);
  // Pure roll +30° turns y towards z: Rx maps (0, 1, 0) to (0, cos, sin).
  Pose6 roll;
  roll.roll_rad = deg_to_rad(30.0);
  const Point3 rolled = apply(transform_from_pose6(roll), Point3{0.0f, 1000.0f, 0.0f});
  DOUBLES_EQUAL(866.0254, rolled.y_mm, 1e-3);
  DOUBLES_EQUAL(500.0, rolled.z_mm, 1e-3);
  // Composition order: R = Rz(yaw) Ry(pitch) Rx(roll).
  Pose6 both;
  both.yaw_rad = kPi / 2;
  both.pitch_rad = deg_to_rad(30.0);
  const Point3 p = apply(transform_from_pose6(both), Point3{1000.0f, 0.0f, 0.0f});
  DOUBLES_EQUAL(0.0, p.x_mm, 1e-3);
  DOUBLES_EQUAL(866.0254, p.y_mm, 1e-3);
  DOUBLES_EQUAL(-500.0, p.z_mm, 1e-3);
}

TEST(RigidFit, Pose6RoundTripsThroughTheTransform) {
  const double cases_deg[][3] = {
      {70.0, -2.5, 1.2}, {-170.0, 45.0, -30.0}, {179.0, -80.0, 120.0},
      {0.0, -89.0, 0.0}, {-45.0, 10.0, -179.0},
  };
  for (const auto& c : cases_deg) {
    Pose6 in;
    in.x_mm = -1234.5;
    in.y_mm = 678.0;
    in.z_mm = -9.0;
    in.yaw_rad = deg_to_rad(c[0]);
    in.pitch_rad = deg_to_rad(c[1]);
    in.roll_rad = deg_to_rad(c[2]);
    const Pose6 out = pose6_from_transform(transform_from_pose6(in));
    DOUBLES_EQUAL(in.x_mm, out.x_mm, 1e-9);
    DOUBLES_EQUAL(in.y_mm, out.y_mm, 1e-9);
    DOUBLES_EQUAL(in.z_mm, out.z_mm, 1e-9);
    DOUBLES_EQUAL(in.yaw_rad, out.yaw_rad, 1e-9);
    DOUBLES_EQUAL(in.pitch_rad, out.pitch_rad, 1e-9);
    DOUBLES_EQUAL(in.roll_rad, out.roll_rad, 1e-9);
  }
}

TEST(RigidFit, TwoPointsAreTooFew) {
  g_from[0] = Point3{0.0f, 0.0f, 0.0f};
  g_from[1] = Point3{1000.0f, 0.0f, 0.0f};
  g_to[0] = g_from[0];
  g_to[1] = g_from[1];
  CHECK(fit(2).status() == Status::kTooFewPoints);
}

TEST(RigidFit, CollinearPointsAreDegenerate) {
  for (std::size_t i = 0; i < 10; ++i) {
    g_from[i] = Point3{100.0f * i, 50.0f * i, 1000.0f};
    g_to[i] = Point3{-100.0f * i, 30.0f * i, 0.0f};
  }
  CHECK(fit(10).status() == Status::kDegenerateGeometry);
}

TEST(RigidFit, CollinearTargetIsDegenerate) {
  Rng rng(15);
  for (std::size_t i = 0; i < 10; ++i) {
    g_from[i] = Point3{static_cast<float>(rng.uniform(-1000.0, 1000.0)),
                       static_cast<float>(rng.uniform(-1000.0, 1000.0)),
                       static_cast<float>(rng.uniform(-1000.0, 1000.0))};
    g_to[i] = Point3{200.0f * i, 0.0f, 0.0f};
  }
  CHECK(fit(10).status() == Status::kDegenerateGeometry);
}

TEST(RigidFit, CoincidentPointsAreDegenerate) {
  for (std::size_t i = 0; i < 5; ++i) {
    g_from[i] = Point3{2500.0f, -1200.0f, 800.0f};
    g_to[i] = Point3{static_cast<float>(i * 300), static_cast<float>(i * i * 100), 7.0f};
  }
  CHECK(fit(5).status() == Status::kDegenerateGeometry);
}

TEST(RigidFit, NanIsRejected) {
  Rng rng(16);
  make_points(10, RigidTransform(), 0.0, rng);
  g_to[4].y_mm = std::numeric_limits<float>::quiet_NaN();
  CHECK(fit(10).status() == Status::kNonFiniteInput);
  g_to[4].y_mm = 0.0f;
  g_from[7].z_mm = std::numeric_limits<float>::infinity();
  CHECK(fit(10).status() == Status::kNonFiniteInput);
}

TEST(RigidFit, SizeMismatchIsInvalid) {
  Rng rng(17);
  make_points(10, RigidTransform(), 0.0, rng);
  CHECK(fit_rigid(Span<const Point3>(g_from, 10), Span<const Point3>(g_to, 9)).status() ==
        Status::kInvalidArgument);
}
