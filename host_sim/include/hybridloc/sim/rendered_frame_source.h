// Rendered frames for the simulated V4L2 stereo camera: a SimFrameSource that renders the left and
// right eye of the current view (robot pose, pan direction, noise seed) with a Renderer, so the
// pictures reach the localizer through the robot's own capture path (SimV4l2Device ->
// hal::V4l2StereoCamera, YUYV side by side). Used by the contract test of the rendered camera and
// by whoever wants the capture path in the loop. Host code.
#pragma once

#include <cstdint>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/sim_stereo_camera.h"

namespace hybridloc::sim {

class RenderedFrameSource final : public SimFrameSource {
 public:
  explicit RenderedFrameSource(const Renderer& renderer) : renderer_(renderer) {}

  // The view the next frames show (every frame renders it again, with the same noise).
  void set_view(const algo::Pose2& robot_in_world, int direction, std::uint64_t seed);
  // The device's eye size must be the world camera's image size (else kInvalidArgument).
  Status fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) override;
  std::uint32_t frames_rendered() const { return frames_; }

 private:
  const Renderer& renderer_;
  algo::Pose2 robot_;
  int direction_ = 0;
  std::uint64_t seed_ = 1;
  RenderedView view_;
  std::uint32_t frames_ = 0;
};

}  // namespace hybridloc::sim
