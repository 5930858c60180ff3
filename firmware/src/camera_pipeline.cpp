// CameraPipeline (camera_pipeline.h): eigenspace and calibration at boot; capture, rectify and
// features per view.
#include "hybridloc/firmware/camera_pipeline.h"

#include <cmath>
#include <cstdio>

#include "hybridloc/base/math.h"

namespace hybridloc::firmware {
namespace {

// Rectified principal points may differ by this much (OpenCV's CALIB_ZERO_DISPARITY makes them equal).
constexpr double kMaxPrincipalPointGapPx = 0.5;

}  // namespace

Status CameraPipeline::refuse(Status s, const char* what, const char* detail) {
  ready_ = false;
  std::snprintf(reason_, sizeof reason_, "%s%s%s", what, detail[0] != '\0' ? ": " : "", detail);
  return s;
}

Status CameraPipeline::init(Span<const std::uint8_t> eigenspace, Span<const char> calibration,
                            const CameraSetup& setup) {
  ready_ = false;
  rectify_ = false;
  if (eigenspace_.load(eigenspace) != Status::kOk) {
    return refuse(Status::kParseError, "PCA-SIFT eigenspace refused",
                  algo::pca_load_error_message(eigenspace_.last_error()));
  }
  if (setup.mount.check() != Status::kOk) return refuse(Status::kInvalidArgument, "camera mount not finite");
  mount_ = setup.mount;
  if (setup.rectified.focal_px > 0.0) {
    geometry_ = setup.rectified;
  } else {
    if (calibration.empty()) return refuse(Status::kInvalidArgument, "no stereo calibration");
    hal::StereoCalibration& calib = calibration_;
    hal::CalibParseError e;
    if (hal::parse_opencv_stereo_yaml(calibration, &calib, &e) != Status::kOk) {
      char detail[96];
      std::snprintf(detail, sizeof detail, "line %u%s%s: %s", e.line, e.key[0] != '\0' ? " " : "", e.key,
                    e.reason);
      return refuse(Status::kParseError, "stereo calibration refused", detail);
    }
    if (calib.left.width_px == 0 || calib.left.height_px == 0)
      return refuse(Status::kParseError, "stereo calibration refused", "no image_width / image_height");
    if (calib.left.width_px > kEyeMaxWidthPx || calib.left.height_px > kEyeMaxHeightPx)
      return refuse(Status::kCapacityExceeded, "stereo calibration refused", "eyes larger than 640 x 480");
    hal::RectifyParams left, right;
    hal::RectifiedStereoGeometry g;
    if (hal::rectify_params_for(calib.left, 0, 0, &left) != Status::kOk ||
        hal::rectify_params_for(calib.right, 0, 0, &right) != Status::kOk ||
        hal::rectified_geometry(calib, 1.0, &g) != Status::kOk) {
      return refuse(Status::kInvalidArgument, "stereo calibration refused", "inconsistent matrices");
    }
    if (std::fabs(g.cx_left_px - g.cx_right_px) > kMaxPrincipalPointGapPx) {
      return refuse(Status::kInvalidArgument, "stereo calibration refused",
                    "rectified principal points differ (rectify with CALIB_ZERO_DISPARITY)");
    }
    if (rectify_left_.build(left) != Status::kOk || rectify_right_.build(right) != Status::kOk)
      return refuse(Status::kInvalidArgument, "stereo calibration refused", "no rectification map");
    geometry_ = algo::StereoCalibration();
    geometry_.focal_px = g.focal_px;
    geometry_.cx_px = g.cx_left_px;
    geometry_.cy_px = g.cy_px;
    geometry_.baseline_mm = g.baseline_mm;
    rectify_ = true;
  }
  if (geometry_.check() != Status::kOk) return refuse(Status::kInvalidArgument, "camera geometry not usable");
  algo::StereoConfig stereo;
  stereo.max_range_mm = setup.max_range_mm;
  if (stereo_.set_config(stereo) != Status::kOk) return refuse(Status::kInvalidArgument, "stereo settings");
  const std::uint8_t directions = setup.directions == 0 ? 1 : setup.directions;
  view_config_ = algo::ViewFeatureConfig();
  view_config_.sift.max_keypoints = 1000;
  view_config_.sector_half_width_px = directions > 1 ? geometry_.focal_px * std::tan(kPi / directions) : 0.0;
  view_config_.max_features = 256;
  if (view_config_.sift.validate() != Status::kOk) return refuse(Status::kInvalidArgument, "SIFT settings");
  ready_ = true;
  reason_[0] = '\0';
  return Status::kOk;
}

Status CameraPipeline::view(hal::StereoCamera& camera, double pan_rad, double tilt_rad,
                            std::uint32_t timeout_ms, VectorRef<algo::Feature>& out,
                            VectorRef<std::uint16_t>* keypoint_of) {
  HL_TRY(capture(camera, timeout_ms));
  return extract(pan_rad, tilt_rad, out, keypoint_of);
}

Status CameraPipeline::capture(hal::StereoCamera& camera, std::uint32_t timeout_ms) {
  if (!ready_) return Status::kInvalidArgument;
  counters_.keypoints = 0;
  counters_.features = 0;
  if (!camera.started()) {
    const Status s = camera.start();
    if (s != Status::kOk) {
      ++counters_.capture_errors;
      return s;
    }
  }
  const Status c = camera.capture(raw_, timeout_ms);
  if (c != Status::kOk) {
    ++counters_.capture_errors;
    return c;
  }
  return Status::kOk;
}

Status CameraPipeline::extract(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out,
                               VectorRef<std::uint16_t>* keypoint_of) {
  if (!ready_) return Status::kInvalidArgument;
  const hal::StereoFrameRef* frame = &raw_;
  if (rectify_) {
    if (raw_.left().width_px() != rectify_left_.width_px() ||
        raw_.left().height_px() != rectify_left_.height_px()) {
      ++counters_.refused_frames;
      return Status::kBufferTooSmall;
    }
    if (hal::rectify_stereo(rectify_left_, rectify_right_, raw_, rectified_) != Status::kOk) {
      ++counters_.refused_frames;
      return Status::kBufferTooSmall;
    }
    frame = &rectified_;
  }
  ++counters_.frames;
  algo::CaptureAngles angles;
  angles.pan_rad = pan_rad;
  angles.tilt_rad = tilt_rad;
  const Status s =
      view_.extract(frame->left(), frame->right(), geometry_, mount_, angles, view_config_, out, keypoint_of);
  counters_.keypoints = view_.counts().keypoints;
  counters_.features = view_.counts().kept;
  if (s != Status::kOk && s != Status::kCapacityExceeded) ++counters_.refused_frames;
  return s;
}

}  // namespace hybridloc::firmware
