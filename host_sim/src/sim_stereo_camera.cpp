// Frame sources of the simulated stereo camera, and the camera bundle.
#include "hybridloc/sim/sim_stereo_camera.h"

namespace hybridloc::sim {

Status PatternFrameSource::fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) {
  for (std::uint32_t y = 0; y < left.height_px(); ++y) {
    for (std::uint32_t x = 0; x < left.width_px(); ++x) {
      left.at(x, y) = left_value(x, y, index);
      right.at(x, y) = right_value(x, y, index);
    }
  }
  return Status::kOk;
}

RecordedFrameSource::RecordedFrameSource(const hal::RecordedCameraConfig& config)
    : recorder_(std::make_unique<hal::RecordedStereoCamera>(clock_, config)),
      frame_(std::make_unique<hal::StereoFrame<hal::kCameraMaxEyeWidthPx, hal::kCameraMaxEyeHeightPx>>()) {
  start_status_ = recorder_->start();
}

Status RecordedFrameSource::fill(std::uint32_t /*index*/, hal::GrayImageRef& left, hal::GrayImageRef& right) {
  HL_TRY(recorder_->capture(*frame_, 0));
  if (frame_->left().width_px() != left.width_px() || frame_->left().height_px() != left.height_px()) {
    return Status::kInvalidArgument;
  }
  for (std::uint32_t y = 0; y < left.height_px(); ++y) {
    for (std::uint32_t x = 0; x < left.width_px(); ++x) {
      left.at(x, y) = frame_->left().at(x, y);
      right.at(x, y) = frame_->right().at(x, y);
    }
  }
  return Status::kOk;
}

SimStereoCamera::SimStereoCamera(const SimV4l2Config& config, SimFrameSource& source)
    : device_(config, source), camera_(device_, clock_, [&config] {
        hal::V4l2CameraConfig c;
        c.device_path = config.path.c_str();
        c.width_px = config.width_px;
        c.height_px = config.height_px;
        return c;
      }()) {}

}  // namespace hybridloc::sim
