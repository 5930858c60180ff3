// OdometryBuffer: ordering, interpolation (theta the short way round), the held last pose, capacity.
#include "hybridloc/hal/odometry.h"

#include <cmath>
#include <limits>

#include "hybridloc/base/math.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

OdometryPose pose(std::uint64_t stamp_us, double x_mm, double y_mm, double theta_rad) {
  OdometryPose p;
  p.stamp_us = stamp_us;
  p.x_mm = x_mm;
  p.y_mm = y_mm;
  p.theta_rad = theta_rad;
  return p;
}

}  // namespace

TEST_GROUP(OdometryBuffer){};

TEST(OdometryBuffer, EmptyHasNoPose) {
  const OdometryBuffer odom;
  OdometryPose out;
  CHECK(odom.pose_at(0, &out) == Status::kDeviceUnavailable);
  CHECK(odom.pose_at(1000, nullptr) == Status::kInvalidArgument);
  LONGS_EQUAL(0, odom.size());
}

TEST(OdometryBuffer, InterpolatesBetweenTheTwoPosesAroundTheStamp) {
  OdometryBuffer odom;
  CHECK(ok(odom.push(pose(1000, 0.0, 0.0, 0.0))));
  CHECK(ok(odom.push(pose(2000, 100.0, 200.0, 0.2))));
  CHECK(ok(odom.push(pose(4000, 100.0, 0.0, -0.2))));
  OdometryPose out;
  CHECK(ok(odom.pose_at(1500, &out)));
  LONGS_EQUAL(1500, out.stamp_us);
  DOUBLES_EQUAL(50.0, out.x_mm, 1e-12);
  DOUBLES_EQUAL(100.0, out.y_mm, 1e-12);
  DOUBLES_EQUAL(0.1, out.theta_rad, 1e-12);
  CHECK(ok(odom.pose_at(3500, &out)));
  DOUBLES_EQUAL(100.0, out.x_mm, 1e-12);
  DOUBLES_EQUAL(50.0, out.y_mm, 1e-12);
  DOUBLES_EQUAL(-0.1, out.theta_rad, 1e-12);
  CHECK(ok(odom.pose_at(2000, &out)));  // at a pose: that pose
  DOUBLES_EQUAL(200.0, out.y_mm, 0.0);
  CHECK(ok(odom.pose_at(1000, &out)));
  DOUBLES_EQUAL(0.0, out.x_mm, 0.0);
  CHECK(odom.pose_at(999, &out) == Status::kOutOfRange);  // before the first
}

TEST(OdometryBuffer, ThetaGoesTheShortWayRound) {
  OdometryBuffer odom;
  CHECK(ok(odom.push(pose(0, 0.0, 0.0, 2.9))));
  CHECK(ok(odom.push(pose(1000, 0.0, 0.0, -2.9))));  // 0.483 rad on through +-pi, not 5.8 rad back
  const double step = 2.0 * kPi - 5.8;
  OdometryPose out;
  CHECK(ok(odom.pose_at(250, &out)));
  DOUBLES_EQUAL(2.9 + 0.25 * step, out.theta_rad, 1e-12);
  CHECK(ok(odom.pose_at(750, &out)));
  DOUBLES_EQUAL(2.9 + 0.75 * step - 2.0 * kPi, out.theta_rad, 1e-12);  // wrapped into [-pi, pi)
  CHECK(out.theta_rad >= -kPi && out.theta_rad < kPi);
}

TEST(OdometryBuffer, TheLastPoseHoldsForMaxAge) {
  OdometryBuffer odom(500);
  CHECK(ok(odom.push(pose(1000, 10.0, 20.0, 0.5))));
  OdometryPose out;
  CHECK(ok(odom.pose_at(1500, &out)));
  LONGS_EQUAL(1000, out.stamp_us);  // the held pose keeps its own stamp
  DOUBLES_EQUAL(10.0, out.x_mm, 0.0);
  CHECK(odom.pose_at(1501, &out) == Status::kOutOfRange);
  OdometryBuffer forever;
  CHECK(ok(forever.push(pose(1000, 10.0, 20.0, 0.5))));
  CHECK(ok(forever.pose_at(1000000000ull, &out)));
  DOUBLES_EQUAL(20.0, out.y_mm, 0.0);
}

TEST(OdometryBuffer, RefusesOlderAndNonFinitePoses) {
  OdometryBuffer odom;
  CHECK(ok(odom.push(pose(2000, 0.0, 0.0, 0.0))));
  CHECK(odom.push(pose(1999, 0.0, 0.0, 0.0)) == Status::kOutOfRange);
  CHECK(odom.push(pose(3000, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0)) == Status::kNonFiniteInput);
  CHECK(odom.push(pose(3000, 0.0, 0.0, std::numeric_limits<double>::infinity())) == Status::kNonFiniteInput);
  LONGS_EQUAL(1, odom.refused());
  LONGS_EQUAL(1, odom.size());
  CHECK(ok(odom.push(pose(2000, 7.0, 0.0, 0.0))));  // the same stamp replaces
  LONGS_EQUAL(1, odom.size());
  OdometryPose out;
  CHECK(ok(odom.pose_at(2000, &out)));
  DOUBLES_EQUAL(7.0, out.x_mm, 0.0);
  odom.clear();
  LONGS_EQUAL(0, odom.size());
  LONGS_EQUAL(1, odom.refused());
  CHECK(odom.pose_at(2000, &out) == Status::kDeviceUnavailable);
  CHECK(ok(odom.push(pose(100, 0.0, 0.0, 0.0))));  // after clear() any stamp starts again
}

TEST(OdometryBuffer, KeepsTheLastCapacityPoses) {
  OdometryBuffer odom;
  const std::size_t pushed = kOdometryBufferCapacity + 44;
  test::HeapGuard guard;
  for (std::size_t i = 0; i < pushed; ++i) {
    CHECK(ok(odom.push(pose(1000 * i, static_cast<double>(i), 0.0, 0.0))));
  }
  LONGS_EQUAL(0, guard.stop());
  LONGS_EQUAL(kOdometryBufferCapacity, odom.size());
  OdometryPose out;
  CHECK(odom.pose_at(1000 * 44 - 1, &out) == Status::kOutOfRange);  // pose 43 was dropped
  CHECK(ok(odom.pose_at(1000 * 44, &out)));
  DOUBLES_EQUAL(44.0, out.x_mm, 0.0);
  for (std::size_t i = 44; i + 1 < pushed; i += 37) {
    CHECK(ok(odom.pose_at(1000 * i + 250, &out)));
    DOUBLES_EQUAL(static_cast<double>(i) + 0.25, out.x_mm, 1e-12);
  }
  CHECK(ok(odom.pose_at(1000 * (pushed - 1), &out)));
  DOUBLES_EQUAL(static_cast<double>(pushed - 1), out.x_mm, 0.0);
}
