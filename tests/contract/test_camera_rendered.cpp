// Rendered frames through the robot's capture path: the renderer's left and right eye, fed to the
// simulated V4L2 device (RenderedFrameSource), captured by the real hal::V4l2StereoCamera (YUYV
// side by side, MMAP streaming), come out with exactly the rendered pixels.
#include <memory>
#include <string>

#include "hybridloc/hal/image.h"
#include "hybridloc/sim/rendered_frame_source.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/sim_stereo_camera.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

hal::StereoFrame<640, 480> g_frame;

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

}  // namespace

TEST_GROUP(CameraRendered){};

TEST(CameraRendered, CapturedFramesCarryTheRenderedPixels) {
  const sim::World home = sim::builtin_home();
  sim::TextureSet textures;
  std::string error;
  CHECK_TRUE_TEXT(
      sim::load_textures(home, std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/textures", &textures, &error),
      error.c_str());
  const sim::Renderer renderer(home, textures);
  sim::RenderedFrameSource source(renderer);
  const algo::Pose2 pose{2000.0, 1200.0, 0.3};
  source.set_view(pose, 5, 42);
  sim::SimV4l2Config config;
  config.width_px = 2 * 640;
  config.height_px = 480;
  auto camera = std::make_unique<sim::SimStereoCamera>(config, source);
  STATUS_EQUAL(Status::kOk, camera->camera().start());
  STATUS_EQUAL(Status::kOk, camera->camera().capture(g_frame, 100));
  LONGS_EQUAL(640, g_frame.left().width_px());
  LONGS_EQUAL(480, g_frame.left().height_px());

  sim::RenderedView left, right;
  sim::RenderOptions options;
  options.seed = 42;
  renderer.render_eye(pose, 5, sim::Eye::kLeft, options, &left);
  renderer.render_eye(pose, 5, sim::Eye::kRight, options, &right);
  long differences = 0;
  for (std::uint32_t y = 0; y < 480; ++y) {
    for (std::uint32_t x = 0; x < 640; ++x) {
      differences += g_frame.left().at(x, y) != left.gray_at(static_cast<int>(x), static_cast<int>(y));
      differences += g_frame.right().at(x, y) != right.gray_at(static_cast<int>(x), static_cast<int>(y));
    }
  }
  LONGS_EQUAL(0, differences);
  CHECK(left.gray != right.gray);  // two eyes, two pictures
  LONGS_EQUAL(1, source.frames_rendered());
  camera->camera().stop();
}

TEST(CameraRendered, AnEyeSizeOtherThanTheWorldCamerasIsAnErrorFrameNotACrash) {
  const sim::World home = sim::builtin_home();
  const sim::TextureSet textures;  // no pictures: the objects get procedural patterns
  const sim::Renderer renderer(home, textures);
  sim::RenderedFrameSource source(renderer);
  sim::SimV4l2Config config;
  config.width_px = 2 * 320;
  config.height_px = 240;
  auto camera = std::make_unique<sim::SimStereoCamera>(config, source);
  STATUS_EQUAL(Status::kOk, camera->camera().start());
  // Every frame comes out as an error frame (short), so the capture gives up with a protocol error.
  STATUS_EQUAL(Status::kProtocolError, camera->camera().capture(g_frame, 100));
  LONGS_EQUAL(0, source.frames_rendered());
  camera->camera().stop();
}
