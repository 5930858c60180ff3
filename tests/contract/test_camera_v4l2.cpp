// V4l2StereoCamera details beyond the shared contract, against the simulated V4L2 device; and an
// opt-in smoke test on a real /dev/video0 (skipped without one).
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/v4l2_stereo_camera.h"
#include "hybridloc/sim/sim_stereo_camera.h"
#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using hybridloc::sim::PatternFrameSource;

namespace {

constexpr std::uint32_t kEyeW = 32;
constexpr std::uint32_t kEyeH = 24;
StereoFrame<kEyeW, kEyeH> g_frame;

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

sim::SimV4l2Config sim_config() {
  sim::SimV4l2Config c;
  c.width_px = 2 * kEyeW;
  c.height_px = kEyeH;
  c.line_padding_bytes = 8;
  return c;
}

}  // namespace

TEST_GROUP(V4l2StereoCamera) {
  PatternFrameSource source;
  ManualClock clock{1000000};
  std::unique_ptr<sim::SimV4l2Device> device;
  std::unique_ptr<V4l2StereoCamera> camera;
  void setup() override {
    device = std::make_unique<sim::SimV4l2Device>(sim_config(), source);
    V4l2CameraConfig vc;
    vc.device_path = "/dev/video-sim";
    camera = std::make_unique<V4l2StereoCamera>(*device, clock, vc);
  }
  void teardown() override {
    camera.reset();
    device.reset();
  }
};

TEST(V4l2StereoCamera, ReadsBackTheAdjustedFormatAndMapsEveryBuffer) {
  STATUS_EQUAL(Status::kOk, camera->start());
  LONGS_EQUAL(2 * kEyeW, camera->frame_width_px());  // asked 1280 x 480, the device gave its own size
  LONGS_EQUAL(kEyeH, camera->frame_height_px());
  LONGS_EQUAL(4 * kEyeW + 8, camera->bytes_per_line());
  LONGS_EQUAL(kV4l2MaxBuffers, camera->buffer_count());
  LONGS_EQUAL(kV4l2MaxBuffers, device->live_mappings());
  LONGS_EQUAL(1, device->open_descriptors());
  CHECK(device->streaming());
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 150));
  LONGS_EQUAL(150, device->last_poll_timeout_ms());  // the wait is bounded by the caller's timeout
  LONGS_EQUAL(PatternFrameSource::right_value(5, 7, 0), g_frame.right().at(5, 7));
  LONGS_EQUAL(1000000, g_frame.stamp_us);
}

TEST(V4l2StereoCamera, UnplugUnmapsAndClosesThenReopensAfterTheInterval) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->unplug();
  STATUS_EQUAL(Status::kDeviceUnavailable, camera->capture(g_frame, 100));
  LONGS_EQUAL(0, device->live_mappings());
  LONGS_EQUAL(0, device->open_descriptors());
  CHECK_FALSE(camera->device_open());
  device->replug();
  STATUS_EQUAL(Status::kDeviceUnavailable, camera->capture(g_frame, 100));  // too soon to retry
  LONGS_EQUAL(0, camera->counters().open_failures);
  clock.advance_us(kCameraDefaultReopenIntervalMs * 1000ull);
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  LONGS_EQUAL(kV4l2MaxBuffers, device->live_mappings());
  LONGS_EQUAL(1, device->open_descriptors());
  LONGS_EQUAL(1, camera->counters().reopens);
}

TEST(V4l2StereoCamera, ReopenWhileStillUnpluggedCountsAFailureAndWaitsAgain) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->unplug();
  STATUS_EQUAL(Status::kDeviceUnavailable, camera->capture(g_frame, 100));
  clock.advance_us(kCameraDefaultReopenIntervalMs * 1000ull);
  STATUS_EQUAL(Status::kDeviceUnavailable, camera->capture(g_frame, 100));
  LONGS_EQUAL(1, camera->counters().open_failures);
  STATUS_EQUAL(Status::kDeviceUnavailable, camera->capture(g_frame, 100));
  LONGS_EQUAL(1, camera->counters().open_failures);
}

TEST(V4l2StereoCamera, OnlyShortFramesEndInProtocolErrorNotAHang) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->inject_short_frames(100);
  STATUS_EQUAL(Status::kProtocolError, camera->capture(g_frame, 100));
  LONGS_EQUAL(kCameraMaxDropsPerCapture + 1, camera->counters().short_frames);
  LONGS_EQUAL(0, camera->counters().frames);
}

TEST(V4l2StereoCamera, RepeatedDqbufEioThatDequeuesCannotDrainTheQueue) {
  STATUS_EQUAL(Status::kOk, camera->start());
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));  // pattern frame 0
  // Twice as many EIOs as buffers, each dequeuing the frame's buffer: without the requeue the
  // queue would be empty after kV4l2MaxBuffers of them and every capture would time out.
  device->inject_dqbuf_eio(2 * kV4l2MaxBuffers, true);
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  LONGS_EQUAL(2 * kV4l2MaxBuffers, camera->counters().io_errors);
  LONGS_EQUAL(kV4l2MaxBuffers, device->queued_buffers());  // every buffer is back in the queue
  LONGS_EQUAL(PatternFrameSource::left_value(4, 9, 2 * kV4l2MaxBuffers + 1), g_frame.left().at(4, 9));
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  LONGS_EQUAL(PatternFrameSource::left_value(4, 9, 2 * kV4l2MaxBuffers + 2), g_frame.left().at(4, 9));
}

TEST(V4l2StereoCamera, DqbufEioThatKeepsTheBufferLosesNoFrame) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->inject_dqbuf_eio(3, false);  // the frame stays done: the next DQBUF returns it
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  LONGS_EQUAL(3, camera->counters().io_errors);
  LONGS_EQUAL(PatternFrameSource::left_value(4, 9, 0), g_frame.left().at(4, 9));
  LONGS_EQUAL(kV4l2MaxBuffers, device->queued_buffers());  // none queued twice, none lost
}

TEST(V4l2StereoCamera, EintrFromPollAndDqbufIsRetried) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->inject_eintr(1, 1);
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 150));
  LONGS_EQUAL(0, camera->counters().io_errors);
  LONGS_EQUAL(PatternFrameSource::right_value(5, 7, 0), g_frame.right().at(5, 7));
  LONGS_EQUAL(150, device->last_poll_timeout_ms());  // retried with the time left (no time passed)
}

TEST(V4l2StereoCamera, EndlessEintrEndsInAnIoErrorNotAHang) {
  STATUS_EQUAL(Status::kOk, camera->start());
  device->inject_eintr(1000, 0);
  STATUS_EQUAL(Status::kIoError, camera->capture(g_frame, 100));
  CHECK(std::string(camera->last_message()).find("EINTR") != std::string::npos);
}

TEST(V4l2StereoCamera, MissingDeviceFailsStartClearly) {
  V4l2CameraConfig vc;
  vc.device_path = "/dev/video-missing";
  V4l2StereoCamera missing(*device, clock, vc);
  STATUS_EQUAL(Status::kDeviceUnavailable, missing.start());
  CHECK(std::string(missing.last_message()).find("cannot open") != std::string::npos);
  LONGS_EQUAL(1, missing.counters().open_failures);
  STATUS_EQUAL(Status::kInvalidArgument, missing.capture(g_frame, 10));
}

TEST(V4l2StereoCamera, StopReleasesTheDeviceAndStartWorksAgain) {
  STATUS_EQUAL(Status::kOk, camera->start());
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  camera->stop();
  LONGS_EQUAL(0, device->live_mappings());
  LONGS_EQUAL(0, device->open_descriptors());
  CHECK_FALSE(device->streaming());
  STATUS_EQUAL(Status::kOk, camera->start());
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 100));
  LONGS_EQUAL(1, g_frame.sequence);
}

TEST(V4l2StereoCamera, SimulatedCameraServesRecordedFilesThroughTheV4l2Path) {
  char tmpl[] = "/tmp/hybridloc_simcam_XXXXXX";
  CHECK(mkdtemp(tmpl) != nullptr);
  const std::string dir = tmpl;
  {
    std::ofstream list(dir + "/list.txt");
    static std::uint8_t both[2 * kEyeW * kEyeH];
    for (std::uint32_t i = 0; i < 3; ++i) {
      for (std::uint32_t y = 0; y < kEyeH; ++y) {
        for (std::uint32_t x = 0; x < kEyeW; ++x) {
          both[y * 2 * kEyeW + x] = PatternFrameSource::left_value(x, y, 10 + i);
          both[y * 2 * kEyeW + kEyeW + x] = PatternFrameSource::right_value(x, y, 10 + i);
        }
      }
      const std::string name = "sbs" + std::to_string(i) + ".pgm";
      std::ofstream f(dir + "/" + name, std::ios::binary);
      f << "P5 " << 2 * kEyeW << " " << kEyeH << " 255\n";
      f.write(reinterpret_cast<const char*>(both), sizeof(both));
      list << name << "\n";
    }
  }
  {
    RecordedCameraConfig rc;
    const std::string list_path = dir + "/list.txt";
    rc.frame_list_path = list_path.c_str();
    sim::RecordedFrameSource recorded(rc);
    STATUS_EQUAL(Status::kOk, recorded.start_status());
    sim::SimStereoCamera simcam(sim_config(), recorded);
    STATUS_EQUAL(Status::kOk, simcam.camera().start());
    for (std::uint32_t i = 0; i < 3; ++i) {
      STATUS_EQUAL(Status::kOk, simcam.camera().capture(g_frame, 100));
      LONGS_EQUAL(PatternFrameSource::left_value(3, 4, 10 + i), g_frame.left().at(3, 4));
      LONGS_EQUAL(PatternFrameSource::right_value(30, 20, 10 + i), g_frame.right().at(30, 20));
    }
    // The recording is over: the device marks the frame short and the driver never delivers it.
    STATUS_EQUAL(Status::kProtocolError, simcam.camera().capture(g_frame, 100));
  }
  std::filesystem::remove_all(dir);
}

// Opt-in: a real camera, when the machine has one (its own ctest entry, contract_RealDeviceV4l2; skipped
// elsewhere, see support/skip.h).
TEST_GROUP(RealDeviceV4l2){};

TEST(RealDeviceV4l2, SmokeTestOnDevVideo0) {
  struct stat st;
  if (::stat("/dev/video0", &st) != 0) HYBRIDLOC_SKIP_TEST("no /dev/video0");
  static LinuxV4l2Io io;
  static MonotonicClock mono;
  static StereoFrame<kCameraMaxEyeWidthPx, kCameraMaxEyeHeightPx> big;
  V4l2CameraConfig vc;
  V4l2StereoCamera real(io, mono, vc);
  const Status s = real.start();
  std::printf("\n  /dev/video0 start: %s (%s)\n", status_message(s), real.last_message());
  if (s != Status::kOk) {
    CHECK(std::strlen(real.last_message()) > 0);  // a clear status, no crash
    HYBRIDLOC_SKIP_TEST("/dev/video0 is not a YUYV streaming camera");
  }
  const Status c = real.capture(big, 2000);
  std::printf("  capture: %s, %ux%u per eye\n", status_message(c), big.left().width_px(),
              big.left().height_px());
  CHECK(c == Status::kOk || c == Status::kTimeout || c == Status::kDeviceUnavailable);
  real.stop();
}
