// Stereo head geometry: checks of the calibration and the mount, pixel + disparity -> camera point,
// camera point -> robot frame. Called by StereoDepth::locate() and by host code (see the header).
#include "hybridloc/algo/stereo_geometry.h"

#include <cmath>

namespace hybridloc::algo {

Status StereoCalibration::check() const {
  if (!std::isfinite(focal_px) || !std::isfinite(focal_y_px) || !std::isfinite(cx_px) ||
      !std::isfinite(cy_px) || !std::isfinite(baseline_mm)) {
    return Status::kNonFiniteInput;
  }
  if (!(focal_px > 0.0) || focal_y_px < 0.0 || !(baseline_mm > 0.0)) return Status::kInvalidArgument;
  return Status::kOk;
}

Status CameraMount::check() const {
  const double v[6] = {height_mm, pivot_x_mm, pivot_y_mm, eye_forward_mm, eye_left_mm, eye_up_mm};
  for (double x : v) {
    if (!std::isfinite(x)) return Status::kNonFiniteInput;
  }
  return Status::kOk;
}

Result<Point3> camera_point_mm(const StereoCalibration& calib, double x_px, double y_px,
                               double disparity_px) {
  if (!std::isfinite(x_px) || !std::isfinite(y_px) || !std::isfinite(disparity_px))
    return Status::kNonFiniteInput;
  if (!(disparity_px > 0.0)) return Status::kOutOfRange;
  const double z = calib.focal_px * calib.baseline_mm / disparity_px;
  const double x = (x_px - calib.cx_px) * z / calib.focal_px;
  const double y = (y_px - calib.cy_px) * z / calib.fy_px();
  return Point3{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

Point3 camera_to_robot_mm(const Point3& camera_mm, const CameraMount& mount, const CaptureAngles& angles) {
  // Head frame at pan = tilt = 0: forward = z_C, left = -x_C, up = -y_C; plus the eye's offset.
  const double fwd = static_cast<double>(camera_mm.z_mm) + mount.eye_forward_mm;
  const double left = -static_cast<double>(camera_mm.x_mm) + mount.eye_left_mm;
  const double up = -static_cast<double>(camera_mm.y_mm) + mount.eye_up_mm;
  // Tilt up by t: Ry(-t) about the head's left axis (forward turns towards up).
  const double ct = std::cos(angles.tilt_rad), st = std::sin(angles.tilt_rad);
  const double fwd_t = ct * fwd - st * up;
  const double up_t = st * fwd + ct * up;
  // Pan by p about z.
  const double cp = std::cos(angles.pan_rad), sp = std::sin(angles.pan_rad);
  return Point3{static_cast<float>(mount.pivot_x_mm + cp * fwd_t - sp * left),
                static_cast<float>(mount.pivot_y_mm + sp * fwd_t + cp * left),
                static_cast<float>(mount.height_mm + up_t)};
}

}  // namespace hybridloc::algo
