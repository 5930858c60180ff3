// CameraPipeline: what the service does with a camera's frames. Known answers: a textured pair whose
// right eye is the left shifted by 20 px puts every feature at Z = f B / d in front of the camera, in
// the pan direction of the view; refusals at boot name their reason; capture errors are counted; a
// view allocates nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/algo/pca_sift.h"
#include "hybridloc/base/math.h"
#include "hybridloc/firmware/camera_pipeline.h"
#include "hybridloc/hal/image.h"
#include "hybridloc/hal/stereo_calibration.h"
#include "hybridloc/hal/stereo_camera.h"
#include "support/heap_guard.h"
#include "support/synthetic_stereo.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using firmware::CameraPipeline;
using firmware::CameraSetup;

namespace {

constexpr double kFocalPx = 500.0;
constexpr double kBaselineMm = 120.0;
constexpr double kDisparityPx = 20.0;  // Z = 500 * 120 / 20 = 3000 mm

CameraPipeline g_pipeline;
std::uint8_t g_eigenspace[algo::kPcaFileBytes + 16];
std::size_t g_eigenspace_bytes = 0;
GrayImage<640, 480> g_left, g_right;
StaticVector<algo::Feature, 1024> g_out;
char g_calibration[hal::kCalibMaxFileBytes];
std::size_t g_calibration_bytes = 0;

Span<const std::uint8_t> eigenspace() {
  if (g_eigenspace_bytes == 0) {
    std::FILE* f = std::fopen(HYBRIDLOC_PCA_EIGENSPACE_PATH, "rb");
    CHECK_TEXT(f != nullptr, HYBRIDLOC_PCA_EIGENSPACE_PATH);
    g_eigenspace_bytes = std::fread(g_eigenspace, 1, sizeof g_eigenspace, f);
    std::fclose(f);
  }
  return Span<const std::uint8_t>(g_eigenspace, g_eigenspace_bytes);
}

Span<const char> sample_calibration() {
  if (g_calibration_bytes == 0) {
    std::FILE* f = std::fopen(HYBRIDLOC_SOURCE_DIR "/docs/calib/stereo-calib-sample.yml", "rb");
    CHECK(f != nullptr);
    g_calibration_bytes = std::fread(g_calibration, 1, sizeof g_calibration, f);
    std::fclose(f);
  }
  return Span<const char>(g_calibration, g_calibration_bytes);
}

CameraSetup rectified_setup(std::uint8_t directions) {
  CameraSetup s;
  s.mount.height_mm = 1200.0;
  s.rectified.focal_px = kFocalPx;
  s.rectified.cx_px = 319.5;
  s.rectified.cy_px = 239.5;
  s.rectified.baseline_mm = kBaselineMm;
  s.directions = directions;
  return s;
}

// A camera that hands out one fixed pair (or an error).
class FixedCamera final : public hal::StereoCamera {
 public:
  Status result = Status::kOk;
  const GrayImageRef* left = nullptr;
  const GrayImageRef* right = nullptr;

 private:
  Status do_start() override { return Status::kOk; }
  Status do_capture(hal::StereoFrameRef& frame, std::uint32_t) override {
    if (result != Status::kOk) return result;
    HL_TRY(frame.set_size(left->width_px(), left->height_px()));
    for (std::uint32_t y = 0; y < left->height_px(); ++y)
      for (std::uint32_t x = 0; x < left->width_px(); ++x) {
        frame.left().at(x, y) = left->at(x, y);
        frame.right().at(x, y) = right->at(x, y);
      }
    return Status::kOk;
  }
  void do_stop() override {}
};

// `cam` started, handing out a textured pair of w x h whose right eye is the left shifted by 20 px.
void show_shifted_pair(FixedCamera& cam, std::uint32_t w, std::uint32_t h) {
  test::TextureParams t;
  t.seed = 7;
  t.components = 48;
  t.min_wavelength_px = 10.0;
  t.max_wavelength_px = 48.0;
  CHECK(test::make_stereo_pair(t, w, h, kDisparityPx, kDisparityPx, h, &g_left, &g_right));
  cam.left = &g_left;
  cam.right = &g_right;
  CHECK(cam.start() == Status::kOk);
}

}  // namespace

TEST_GROUP(CameraPipeline){void setup() override{g_out.clear();
}
}
;

TEST(CameraPipeline, FeaturesOfAShiftedPairLieAtTheirStereoDepthInThePanDirection) {
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(), rectified_setup(1)) == Status::kOk);
  CHECK_FALSE(g_pipeline.rectifies());
  FixedCamera cam;
  show_shifted_pair(cam, 640, 480);
  const double pan_rad = kPi / 2.0;  // looking along robot +y
  const std::uint32_t frames_before = g_pipeline.counters().frames;
  const Status s = g_pipeline.view(cam, pan_rad, 0.0, 100, g_out);
  CHECK_TEXT(s == Status::kOk, status_message(s));
  CHECK_TEXT(g_out.size() >= 30, std::to_string(g_out.size()).c_str());
  const double z_mm = kFocalPx * kBaselineMm / kDisparityPx;
  double errors_mm[1024];
  std::size_t n = 0;
  for (const algo::Feature& f : g_out) {
    errors_mm[n++] = std::fabs(f.position_mm.y_mm - z_mm);
    CHECK(std::fabs(f.position_mm.x_mm) < 0.7 * z_mm);  // within the image's half width of the axis
  }
  std::sort(errors_mm, errors_mm + n);
  char what[96];
  std::snprintf(what, sizeof what, "%zu features: median %.1f mm, worst %.1f mm off %.0f", n,
                errors_mm[n / 2], errors_mm[n - 1], z_mm);
  std::printf("\n%s\n", what);
  // Measured: median 8.5 mm, worst 27.4 mm (the sub-pixel disparity of an exact 20 px shift is
  // within 0.06 px for most keypoints, 0.18 px at worst).
  CHECK_TEXT(errors_mm[n / 2] < 12.0, what);
  CHECK_TEXT(errors_mm[n - 1] < 35.0, what);
  LONGS_EQUAL(frames_before + 1, g_pipeline.counters().frames);
  LONGS_EQUAL(g_out.size(), g_pipeline.counters().features);
}

TEST(CameraPipeline, EachViewKeepsOnlyItsSector) {
  // 8 directions: a view keeps keypoints within f tan(22.5 deg) = 207 px of the centre column, so
  // its features lie within 22.5 deg of the view's axis.
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(), rectified_setup(8)) == Status::kOk);
  FixedCamera cam;
  show_shifted_pair(cam, 640, 480);
  CHECK(g_pipeline.view(cam, 0.0, 0.0, 100, g_out) == Status::kOk);
  CHECK(g_out.size() >= 10);
  for (const algo::Feature& f : g_out) {
    const double bearing = std::atan2(f.position_mm.y_mm, f.position_mm.x_mm);
    CHECK_TEXT(std::fabs(bearing) <= 22.5 * kPi / 180.0 + 0.01, std::to_string(bearing).c_str());
  }
}

TEST(CameraPipeline, AViewAllocatesNothing) {
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(), rectified_setup(8)) == Status::kOk);
  FixedCamera cam;
  show_shifted_pair(cam, 640, 480);
  test::HeapGuard guard;
  const Status s = g_pipeline.view(cam, 0.0, 0.0, 100, g_out);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
}

TEST(CameraPipeline, CaptureErrorsAreReturnedAndCounted) {
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(), rectified_setup(8)) == Status::kOk);
  FixedCamera cam;
  CHECK(cam.start() == Status::kOk);
  cam.result = Status::kDeviceUnavailable;
  const std::uint32_t before = g_pipeline.counters().capture_errors;
  CHECK(g_pipeline.view(cam, 0.0, 0.0, 100, g_out) == Status::kDeviceUnavailable);
  cam.result = Status::kTimeout;
  CHECK(g_pipeline.view(cam, 0.0, 0.0, 100, g_out) == Status::kTimeout);
  LONGS_EQUAL(before + 2, g_pipeline.counters().capture_errors);
  LONGS_EQUAL(0, g_out.size());
}

TEST(CameraPipeline, TheSampleCalibrationBuildsRectificationAndItsGeometry) {
  CameraSetup setup;
  setup.mount.height_mm = 1200.0;
  CHECK(g_pipeline.init(eigenspace(), sample_calibration(), setup) == Status::kOk);
  CHECK(g_pipeline.ready());
  CHECK(g_pipeline.rectifies());
  // docs/calib/stereo-calib-sample.yml: P1 fx 520.475, P2 -fx B = -43523.1 (25 mm squares).
  DOUBLES_EQUAL(520.475, g_pipeline.geometry().focal_px, 0.001);
  DOUBLES_EQUAL(83.622, g_pipeline.geometry().baseline_mm, 0.001);
  // A frame of another size than the calibration's is refused, not rectified wrongly.
  FixedCamera cam;
  show_shifted_pair(cam, 320, 240);
  const std::uint32_t refused = g_pipeline.counters().refused_frames;
  CHECK(g_pipeline.view(cam, 0.0, 0.0, 100, g_out) == Status::kBufferTooSmall);
  LONGS_EQUAL(refused + 1, g_pipeline.counters().refused_frames);
}

TEST(CameraPipeline, RefusalsAtBootNameTheirReason) {
  CameraSetup raw;  // a camera that needs a calibration
  std::uint8_t junk[64] = {1, 2, 3};
  CHECK(g_pipeline.init(Span<const std::uint8_t>(junk, sizeof junk), sample_calibration(), raw) !=
        Status::kOk);
  CHECK_FALSE(g_pipeline.ready());
  CHECK_TEXT(std::strstr(g_pipeline.reason(), "PCA-SIFT eigenspace refused") != nullptr, g_pipeline.reason());

  CHECK(g_pipeline.init(eigenspace(), Span<const char>(), raw) == Status::kInvalidArgument);
  STRCMP_EQUAL("no stereo calibration", g_pipeline.reason());

  const char garbage[] = "%YAML:1.0\nM1: [1, 2\n";
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(garbage, sizeof garbage - 1), raw) ==
        Status::kParseError);
  CHECK_TEXT(std::strstr(g_pipeline.reason(), "stereo calibration refused") != nullptr, g_pipeline.reason());

  // The sample with the right eye's principal point moved: depth would be biased, so it is refused.
  char moved[hal::kCalibMaxFileBytes];
  const Span<const char> sample = sample_calibration();
  std::memcpy(moved, sample.data(), sample.size());
  char* p2 = std::strstr(moved, "P2:");
  CHECK(p2 != nullptr);
  char* cx = std::strstr(p2, "3.5057982254028320e+02");
  CHECK(cx != nullptr);
  std::memcpy(cx, "3.6057982254028320e+02", 22);
  CHECK(g_pipeline.init(eigenspace(), Span<const char>(moved, sample.size()), raw) ==
        Status::kInvalidArgument);
  CHECK_TEXT(std::strstr(g_pipeline.reason(), "CALIB_ZERO_DISPARITY") != nullptr, g_pipeline.reason());

  // And it recovers: a good init after the refusals is ready.
  CHECK(g_pipeline.init(eigenspace(), sample_calibration(), raw) == Status::kOk);
  CHECK(g_pipeline.ready());
  STRCMP_EQUAL("", g_pipeline.reason());
}
