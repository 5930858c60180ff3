// Stereo head geometry (algo/src/stereo_geometry.cpp): pixel + disparity -> camera point, and the
// camera -> robot transform for pan, tilt and mount offsets, against the simulator's convention
// (host_sim/src/camera_sim.cpp) and hand-computed answers.
#include "hybridloc/algo/stereo_geometry.h"

#include <cmath>
#include <limits>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
StereoCalibration calibration() {
  StereoCalibration c;
  c.focal_px = 500.0;
  c.cx_px = 320.0;
  c.cy_px = 240.0;
  c.baseline_mm = 100.0;
  return c;
}
}  // namespace

TEST_GROUP(StereoGeometry){};

TEST(StereoGeometry, DisparityGivesDepthAndThePixelGivesTheRay) {
  const Result<Point3> p = camera_point_mm(calibration(), 420.0, 190.0, 25.0);
  CHECK(p.ok());
  DOUBLES_EQUAL(2000.0, p->z_mm, 1e-3);  // 500 * 100 / 25
  DOUBLES_EQUAL(400.0, p->x_mm, 1e-3);   // (420 - 320) * 2000 / 500
  DOUBLES_EQUAL(-200.0, p->y_mm, 1e-3);  // (190 - 240) * 2000 / 500
  StereoCalibration c = calibration();
  c.focal_y_px = 250.0;
  DOUBLES_EQUAL(-400.0, camera_point_mm(c, 420.0, 190.0, 25.0)->y_mm, 1e-3);
}

TEST(StereoGeometry, NoPositiveDisparityNoPoint) {
  CHECK(camera_point_mm(calibration(), 10.0, 10.0, 0.0).status() == Status::kOutOfRange);
  CHECK(camera_point_mm(calibration(), 10.0, 10.0, -1.0).status() == Status::kOutOfRange);
  CHECK(camera_point_mm(calibration(), std::nan(""), 10.0, 3.0).status() == Status::kNonFiniteInput);
}

TEST(StereoGeometry, CalibrationChecks) {
  CHECK(calibration().check() == Status::kOk);
  StereoCalibration c = calibration();
  c.baseline_mm = 0.0;
  CHECK(c.check() == Status::kInvalidArgument);
  c = calibration();
  c.focal_px = -1.0;
  CHECK(c.check() == Status::kInvalidArgument);
  c = calibration();
  c.cx_px = std::numeric_limits<double>::infinity();
  CHECK(c.check() == Status::kNonFiniteInput);
  CameraMount m;
  m.eye_up_mm = std::nan("");
  CHECK(m.check() == Status::kNonFiniteInput);
}

TEST(StereoGeometry, MatchesTheSimulatorConventionInEveryPanDirection) {
  // camera_sim.cpp: fwd = z, left = -x, then (cp fwd - sp left, sp fwd + cp left, height - y)
  // with pan phi = 2 pi k / 8, the camera centre above the robot origin.
  CameraMount mount;
  mount.height_mm = 1150.0;
  const Point3 cam{-300.0f, 150.0f, 2500.0f};
  for (int k = 0; k < 8; ++k) {
    const double phi = 2.0 * kPi * k / 8.0;
    const double cp = std::cos(phi), sp = std::sin(phi);
    const double fwd = 2500.0, left = 300.0;
    const Point3 r = camera_to_robot_mm(cam, mount, CaptureAngles{phi, 0.0});
    DOUBLES_EQUAL(cp * fwd - sp * left, r.x_mm, 1e-3);
    DOUBLES_EQUAL(sp * fwd + cp * left, r.y_mm, 1e-3);
    DOUBLES_EQUAL(1150.0 - 150.0, r.z_mm, 1e-3);
  }
}

TEST(StereoGeometry, TiltUpRaisesTheOpticalAxis) {
  CameraMount mount;
  mount.height_mm = 1000.0;
  const Point3 ahead{0.0f, 0.0f, 2000.0f};
  const Point3 r = camera_to_robot_mm(ahead, mount, CaptureAngles{0.0, deg_to_rad(30.0)});
  DOUBLES_EQUAL(2000.0 * std::cos(deg_to_rad(30.0)), r.x_mm, 1e-2);
  DOUBLES_EQUAL(0.0, r.y_mm, 1e-3);
  DOUBLES_EQUAL(1000.0 + 2000.0 * std::sin(deg_to_rad(30.0)), r.z_mm, 1e-2);
  // Image "down" (camera +y) is perpendicular to the tilted axis: tilted back, it points forward-down.
  const Point3 down =
      camera_to_robot_mm(Point3{0.0f, 100.0f, 0.0f}, mount, CaptureAngles{0.0, deg_to_rad(30.0)});
  DOUBLES_EQUAL(100.0 * std::sin(deg_to_rad(30.0)), down.x_mm, 1e-3);
  DOUBLES_EQUAL(1000.0 - 100.0 * std::cos(deg_to_rad(30.0)), down.z_mm, 1e-3);
  // Pan 90° and tilt down 90°: the axis points at the floor.
  const Point3 floor = camera_to_robot_mm(ahead, mount, CaptureAngles{deg_to_rad(90.0), deg_to_rad(-90.0)});
  DOUBLES_EQUAL(0.0, floor.x_mm, 1e-2);
  DOUBLES_EQUAL(0.0, floor.y_mm, 1e-2);
  DOUBLES_EQUAL(-1000.0, floor.z_mm, 1e-2);
}

TEST(StereoGeometry, TheEyeOffsetTurnsWithTheHead) {
  // Pivot 200 mm forward of the robot origin; the left eye 50 mm left and 80 mm above the pivot.
  CameraMount mount;
  mount.height_mm = 900.0;
  mount.pivot_x_mm = 200.0;
  mount.eye_left_mm = 50.0;
  mount.eye_up_mm = 80.0;
  const Point3 origin{0.0f, 0.0f, 0.0f};  // the eye itself
  const Point3 r0 = camera_to_robot_mm(origin, mount, CaptureAngles{});
  DOUBLES_EQUAL(200.0, r0.x_mm, 1e-3);
  DOUBLES_EQUAL(50.0, r0.y_mm, 1e-3);
  DOUBLES_EQUAL(980.0, r0.z_mm, 1e-3);
  // Panned 180°, the eye is 50 mm to the right of the pivot.
  const Point3 r1 = camera_to_robot_mm(origin, mount, CaptureAngles{kPi, 0.0});
  DOUBLES_EQUAL(200.0, r1.x_mm, 1e-3);
  DOUBLES_EQUAL(-50.0, r1.y_mm, 1e-3);
  DOUBLES_EQUAL(980.0, r1.z_mm, 1e-3);
}
