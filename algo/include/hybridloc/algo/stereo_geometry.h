// Geometry of the stereo head: the rectified pair's calibration, where the head sits on the robot
// (CameraMount) and the pan/tilt angles of one capture; turns a left-image pixel and its disparity
// into a 3D point in the robot frame {R}. Called by StereoDepth (stereo_depth.h) and by tests and
// host code that need the same convention as the simulator (host_sim/src/camera_sim.cpp).
//
// Frames: robot {R} x forward, y left, z up. Camera (left eye, reference) x right, y down, z
// forward; the right eye is baseline_mm to the left eye's right (+x camera). The head frame {H}
// turns with the pan/tilt unit: pan rotates {H} about the robot's z axis (pan 0 looks along robot
// +x, positive pan turns to the left, towards +y), tilt rotates it about the camera's horizontal
// axis (positive tilt looks up). With pan = tilt = 0 {H} has the robot's axes.
#pragma once

#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/result.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// Intrinsics of the rectified pair (both eyes share them after rectification).
struct StereoCalibration {
  double focal_px = 0.0;    // f_x of the rectified images
  double focal_y_px = 0.0;  // f_y; 0 means square pixels (f_y = f_x)
  double cx_px = 0.0;       // principal point of the left rectified image
  double cy_px = 0.0;
  double baseline_mm = 0.0;  // distance between the optical centres, right eye to the left eye's right

  // kInvalidArgument when a focal length or the baseline is not positive, kNonFiniteInput on NaN/inf.
  Status check() const;
  double fy_px() const { return focal_y_px > 0.0 ? focal_y_px : focal_px; }
};

// Where the pan/tilt head sits on the robot. The defaults match the simulator: the left eye's
// optical centre on the pan axis above the robot origin, at height_mm.
struct CameraMount {
  double height_mm = 0.0;   // pan/tilt pivot above the robot origin (robot z)
  double pivot_x_mm = 0.0;  // pivot in {R}
  double pivot_y_mm = 0.0;
  // Left eye's optical centre from the pivot, in {H} (x forward, y left, z up at pan = tilt = 0):
  // it turns with the head.
  double eye_forward_mm = 0.0;
  double eye_left_mm = 0.0;
  double eye_up_mm = 0.0;

  Status check() const;  // kNonFiniteInput on NaN/inf
};

// Pan/tilt angles of one capture.
struct CaptureAngles {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

// Camera-frame point (x right, y down, z forward, mm) of left pixel (x_px, y_px) at disparity
// disparity_px: Z = f_x B / d, X = (x - c_x) Z / f_x, Y = (y - c_y) Z / f_y.
// kOutOfRange when disparity_px <= 0 (no finite depth), kNonFiniteInput on NaN/inf.
Result<Point3> camera_point_mm(const StereoCalibration& calib, double x_px, double y_px, double disparity_px);

// A camera-frame point (mm) in the robot frame: p_R = pivot + Rz(pan) Ry(-tilt) (eye + level(p_C)),
// where level() maps camera axes to head axes (forward = z, left = -x, up = -y).
Point3 camera_to_robot_mm(const Point3& camera_mm, const CameraMount& mount, const CaptureAngles& angles);

}  // namespace hybridloc::algo
