// RenderedFrameSource (rendered_frame_source.h): both eyes of the current view into the simulated
// V4L2 device's frame.
#include "hybridloc/sim/rendered_frame_source.h"

namespace hybridloc::sim {

void RenderedFrameSource::set_view(const algo::Pose2& robot_in_world, int direction, std::uint64_t seed) {
  robot_ = robot_in_world;
  direction_ = direction;
  seed_ = seed;
}

Status RenderedFrameSource::fill(std::uint32_t /*index*/, hal::GrayImageRef& left, hal::GrayImageRef& right) {
  const CameraSpec& cam = renderer_.world().camera;
  if (left.width_px() != static_cast<std::uint32_t>(cam.image_width_px) ||
      left.height_px() != static_cast<std::uint32_t>(cam.image_height_px) ||
      right.width_px() != left.width_px() || right.height_px() != left.height_px()) {
    return Status::kInvalidArgument;
  }
  RenderOptions options;
  options.seed = seed_;
  hal::GrayImageRef* eyes[2] = {&left, &right};
  for (int e = 0; e < 2; ++e) {
    renderer_.render_eye(robot_, direction_, e == 0 ? Eye::kLeft : Eye::kRight, options, &view_);
    for (std::uint32_t y = 0; y < left.height_px(); ++y) {
      for (std::uint32_t x = 0; x < left.width_px(); ++x) {
        eyes[e]->at(x, y) = view_.gray_at(static_cast<int>(x), static_cast<int>(y));
      }
    }
  }
  ++frames_;
  return Status::kOk;
}

}  // namespace hybridloc::sim
