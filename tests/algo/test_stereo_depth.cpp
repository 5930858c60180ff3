// StereoDepth (algo/src/stereo_depth.cpp) on synthetic rectified pairs with known disparities:
// integer and half-pixel shifts, two depths, every rejection reason and its counter, refused
// calls (sizes, capacities), 3D points through the mount, and zero heap across a stereo step.
#include "hybridloc/algo/stereo_depth.h"

#include <cmath>
#include <limits>

#include "support/heap_guard.h"
#include "support/synthetic_stereo.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

constexpr std::uint32_t kW = 320, kH = 240;
GrayImage<kW, kH> g_left, g_right;
constexpr std::size_t kGridPoints = 96;
ImagePoint g_points[kGridPoints];
StereoMatch g_out[kGridPoints];

// 12 x 8 keypoints between x = 90..300 and y = 20..220, off the pixel grid.
Span<const ImagePoint> grid_points() {
  std::size_t k = 0;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 12; ++i) {
      g_points[k++] = ImagePoint{90.3f + 19.0f * i, 20.6f + 28.0f * j};
    }
  }
  return Span<const ImagePoint>(g_points, k);
}

StereoConfig config_up_to(std::int32_t max_disparity_px) {
  StereoConfig c;
  c.max_disparity_px = max_disparity_px;
  return c;
}

}  // namespace

TEST_GROUP(StereoDepth){};

TEST(StereoDepth, IntegerShiftIsFoundAtEveryTexturedKeypoint) {
  CHECK(test::make_stereo_pair(test::TextureParams{}, kW, kH, 17.0, 17.0, 0, &g_left, &g_right));
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  // The parabola through the ZNCC peak is biased by the window's asymmetry: measured on five
  // textures, at most 0.26 px and 0.055 px on average (docs/stereo.md).
  double sum_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    CHECK_TEXT(g_out[i].valid, stereo_reject_name(g_out[i].reject));
    DOUBLES_EQUAL(17.0, g_out[i].disparity_px, 0.3);
    CHECK(g_out[i].zncc > 0.99f);
    sum_err += std::fabs(g_out[i].disparity_px - 17.0);
  }
  CHECK(sum_err / static_cast<double>(pts.size()) < 0.07);
  LONGS_EQUAL(pts.size(), sd.counters().keypoints);
  LONGS_EQUAL(pts.size(), sd.counters().matched);
}

TEST(StereoDepth, HalfPixelShiftIsFoundToAFifthOfAPixel) {
  CHECK(test::make_stereo_pair(test::TextureParams{}, kW, kH, 10.5, 10.5, 0, &g_left, &g_right));
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  double sum_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    CHECK(g_out[i].valid);
    DOUBLES_EQUAL(10.5, g_out[i].disparity_px, 0.2);  // measured at most 0.16 px
    sum_err += std::fabs(g_out[i].disparity_px - 10.5);
  }
  CHECK(sum_err / static_cast<double>(pts.size()) < 0.03);  // measured 0.014 .. 0.021 px
}

TEST(StereoDepth, TwoDepthsGiveTwoDisparities) {
  CHECK(test::make_stereo_pair(test::TextureParams{7}, kW, kH, 8.0, 31.0, 120, &g_left, &g_right));
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float y = pts[i].y_px;
    if (std::fabs(y - 120.0f) < 8.0f) continue;  // the window straddles the step
    CHECK(g_out[i].valid);
    DOUBLES_EQUAL(y < 120.0f ? 8.0 : 31.0, g_out[i].disparity_px, 0.3);
  }
}

TEST(StereoDepth, FlatImageIsLowTexture) {
  CHECK(g_left.set_size(kW, kH) == Status::kOk);
  CHECK(g_right.set_size(kW, kH) == Status::kOk);
  for (std::uint32_t y = 0; y < kH; ++y) {
    for (std::uint32_t x = 0; x < kW; ++x) {
      g_left.at(x, y) = static_cast<std::uint8_t>(100 + (x + y) % 2);  // a deviation of 0.5 gray levels
      g_right.at(x, y) = 100;
    }
  }
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    CHECK(!g_out[i].valid);
    CHECK(g_out[i].reject == StereoReject::kLowTexture);
  }
  LONGS_EQUAL(pts.size(), sd.counters().low_texture);
  LONGS_EQUAL(0, sd.counters().matched);
}

TEST(StereoDepth, PeriodicStripesAreAmbiguous) {
  CHECK(test::make_striped_pair(kW, kH, 12, 20, &g_left, &g_right));
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  // Every period-12 copy scores the same: none may be reported as a match.
  LONGS_EQUAL(0, sd.counters().matched);
  CHECK(sd.counters().ambiguous >= pts.size() * 9 / 10);
}

TEST(StereoDepth, WindowsOffTheImageAreOutOfImage) {
  CHECK(test::make_stereo_pair(test::TextureParams{}, kW, kH, 17.0, 17.0, 0, &g_left, &g_right));
  StereoDepth sd(config_up_to(64));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const ImagePoint pts[] = {{2.0f, 100.0f},   {100.0f, 2.0f}, {100.0f, 238.0f}, {318.0f, 100.0f},
                            {-40.0f, 100.0f}, {100.0f, 1e9f}, {nan, 50.0f},     {100.0f, nan},
                            {22.3f, 100.0f}};  // the last: its match (x = 5) puts the window at the right
                                               // image's border
  StereoMatch out[9];
  CHECK(sd.match(g_left, g_right, Span<const ImagePoint>(pts, 9), Span<StereoMatch>(out, 9)) == Status::kOk);
  for (const StereoMatch& m : out) {
    CHECK(!m.valid);
    CHECK_TEXT(m.reject == StereoReject::kOutOfImage, stereo_reject_name(m.reject));
  }
  LONGS_EQUAL(9, sd.counters().out_of_image);
}

TEST(StereoDepth, DisparityBeyondTheSearchRangeIsOutOfRange) {
  // A finer texture (wavelengths 5-20 px): a wrong disparity correlates poorly.
  test::TextureParams fine;
  fine.min_wavelength_px = 5.0;
  fine.max_wavelength_px = 20.0;
  CHECK(test::make_stereo_pair(fine, kW, kH, 31.0, 31.0, 0, &g_left, &g_right));
  StereoDepth sd(config_up_to(30));  // the true disparity is one pixel beyond the searched range
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  // The curve climbs to the limit (out of range) or finds nothing good (low correlation);
  // measured 93 of 96 out of range, 3 low correlation.
  CHECK(sd.counters().out_of_range >= pts.size() * 9 / 10);
  LONGS_EQUAL(pts.size(), sd.counters().out_of_range + sd.counters().low_correlation);
  LONGS_EQUAL(0, sd.counters().matched);
}

TEST(StereoDepth, AWindowWhoseRightMatchPrefersAnotherLeftWindowIsLeftRightInconsistent) {
  CHECK(test::make_stereo_pair(test::TextureParams{3}, kW, kH, 12.0, 12.0, 0, &g_left, &g_right));
  // The left window at (150, 100) gets noise; an exact copy of its original is pasted 30 px to
  // the right in the left image only. Left -> right still finds d = 12 (the noisy window is
  // closest to its own right view), but right -> left prefers the exact copy (d = 42).
  const int r = StereoConfig().window_radius_px;
  std::uint32_t noise = 12345u;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const std::uint32_t x = static_cast<std::uint32_t>(150 + dx), y = static_cast<std::uint32_t>(100 + dy);
      g_left.at(x + 30, y) = g_left.at(x, y);
      noise = noise * 1664525u + 1013904223u;
      const int v = g_left.at(x, y) + static_cast<int>((noise >> 24) % 41) - 20;
      g_left.at(x, y) = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }
  StereoDepth sd(config_up_to(64));
  const ImagePoint p{150.0f, 100.0f};
  StereoMatch m;
  CHECK(sd.match(g_left, g_right, Span<const ImagePoint>(&p, 1), Span<StereoMatch>(&m, 1)) == Status::kOk);
  CHECK(!m.valid);
  CHECK_TEXT(m.reject == StereoReject::kLeftRightInconsistent, stereo_reject_name(m.reject));
  LONGS_EQUAL(1, sd.counters().left_right_inconsistent);
}

TEST(StereoDepth, PairsOfDifferentSizesAreRefused) {
  CHECK(g_left.set_size(kW, kH) == Status::kOk);
  CHECK(g_right.set_size(kW, kH - 1) == Status::kOk);
  StereoDepth sd;
  const Span<const ImagePoint> pts = grid_points();
  g_out[0].disparity_px = 123.0f;
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kInvalidArgument);
  DOUBLES_EQUAL(123.0, g_out[0].disparity_px, 0.0);  // untouched
  LONGS_EQUAL(1, sd.counters().refused_calls);
  STRCMP_EQUAL("the left and right images differ in size", sd.last_refusal());
  LONGS_EQUAL(0, sd.counters().keypoints);
  CHECK(g_right.set_size(0, 0) == Status::kOk);
  CHECK(g_left.set_size(0, 0) == Status::kOk);
  CHECK(sd.match(g_left, g_right, pts, Span<StereoMatch>(g_out, kGridPoints)) == Status::kInvalidArgument);
  LONGS_EQUAL(2, sd.counters().refused_calls);
}

TEST(StereoDepth, OverCapacityIsRefused) {
  // An image wider than kStereoMaxImageSidePx.
  static std::uint8_t wide_l[kStereoMaxImageSidePx + 1], wide_r[kStereoMaxImageSidePx + 1];
  GrayImageRef wl(wide_l, sizeof wide_l), wr(wide_r, sizeof wide_r);
  CHECK(wl.set_size(kStereoMaxImageSidePx + 1, 1) == Status::kOk);
  CHECK(wr.set_size(kStereoMaxImageSidePx + 1, 1) == Status::kOk);
  StereoDepth sd;
  const ImagePoint p{100.0f, 0.0f};
  StereoMatch m;
  CHECK(sd.match(wl, wr, Span<const ImagePoint>(&p, 1), Span<StereoMatch>(&m, 1)) ==
        Status::kCapacityExceeded);
  // More keypoints than kStereoMaxKeypoints.
  static ImagePoint many[kStereoMaxKeypoints + 1];
  static StereoMatch many_out[kStereoMaxKeypoints + 1];
  CHECK(test::make_stereo_pair(test::TextureParams{}, kW, kH, 5.0, 5.0, 0, &g_left, &g_right));
  CHECK(sd.match(g_left, g_right, Span<const ImagePoint>(many, kStereoMaxKeypoints + 1),
                 Span<StereoMatch>(many_out, kStereoMaxKeypoints + 1)) == Status::kCapacityExceeded);
  // An output shorter than the keypoints.
  CHECK(sd.match(g_left, g_right, grid_points(), Span<StereoMatch>(g_out, 3)) == Status::kBufferTooSmall);
  LONGS_EQUAL(3, sd.counters().refused_calls);
  LONGS_EQUAL(0, sd.counters().keypoints);
}

TEST(StereoDepth, BadConfigurationsAreRefused) {
  StereoDepth sd;
  StereoConfig c;
  c.max_disparity_px = kStereoMaxDisparityPx + 1;
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  c = StereoConfig();
  c.min_disparity_px = 10;
  c.max_disparity_px = 10;
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  c = StereoConfig();
  c.window_radius_px = 0;
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  c.window_radius_px = kStereoMaxWindowRadiusPx + 1;
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  c = StereoConfig();
  c.uniqueness_ratio = 0.0f;
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  c = StereoConfig();
  c.min_zncc = std::numeric_limits<float>::quiet_NaN();
  CHECK(sd.set_config(c) == Status::kInvalidArgument);
  LONGS_EQUAL(256, sd.config().max_disparity_px);  // unchanged
  c = StereoConfig();
  c.window_radius_px = 7;
  CHECK(sd.set_config(c) == Status::kOk);
  LONGS_EQUAL(7, sd.config().window_radius_px);
}

TEST(StereoDepth, ComputePlacesAFrontoParallelPlaneInTheRobotFrame) {
  // f = 400 px, B = 120 mm, d = 16 px: the plane is 3000 mm ahead of the left eye.
  CHECK(test::make_stereo_pair(test::TextureParams{5}, kW, kH, 16.0, 16.0, 0, &g_left, &g_right));
  StereoCalibration calib;
  calib.focal_px = 400.0;
  calib.cx_px = 160.0;
  calib.cy_px = 120.0;
  calib.baseline_mm = 120.0;
  CameraMount mount;
  mount.height_mm = 1000.0;
  StereoDepth sd(config_up_to(64));
  const Span<const ImagePoint> pts = grid_points();
  // Pan 90°: the camera looks along the robot's +y.
  CHECK(sd.compute(g_left, g_right, pts, calib, mount, CaptureAngles{deg_to_rad(90.0), 0.0},
                   Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    CHECK(g_out[i].valid);
    const double z = 400.0 * 120.0 / 16.0;
    DOUBLES_EQUAL(16.0, g_out[i].disparity_px, 0.3);
    // Exact geometry at the measured disparity, and within the 0.3 px disparity tolerance of the truth.
    const double zm = 400.0 * 120.0 / g_out[i].disparity_px;
    DOUBLES_EQUAL(zm, g_out[i].robot_mm.y_mm, 0.5);  // forward = +y
    DOUBLES_EQUAL(z, g_out[i].robot_mm.y_mm, z * 0.3 / 16.0);
    DOUBLES_EQUAL((pts[i].x_px - 160.0) * zm / 400.0, g_out[i].robot_mm.x_mm,
                  0.5);  // camera right = robot +x
    DOUBLES_EQUAL(1000.0 - (pts[i].y_px - 120.0) * zm / 400.0, g_out[i].robot_mm.z_mm, 0.5);
  }
}

TEST(StereoDepth, PointsBeyondMaxRangeAreOutOfRange) {
  CHECK(test::make_stereo_pair(test::TextureParams{5}, kW, kH, 16.0, 16.0, 0, &g_left, &g_right));
  StereoCalibration calib;
  calib.focal_px = 400.0;
  calib.baseline_mm = 120.0;
  StereoConfig c = config_up_to(64);
  c.max_range_mm = 2500.0f;  // the plane is at 3000 mm
  StereoDepth sd(c);
  const Span<const ImagePoint> pts = grid_points();
  CHECK(sd.compute(g_left, g_right, pts, calib, CameraMount{}, CaptureAngles{},
                   Span<StereoMatch>(g_out, kGridPoints)) == Status::kOk);
  LONGS_EQUAL(0, sd.counters().matched);
  LONGS_EQUAL(pts.size(), sd.counters().out_of_range);
  for (std::size_t i = 0; i < pts.size(); ++i) CHECK(g_out[i].reject == StereoReject::kOutOfRange);
}

TEST(StereoDepth, BadCalibrationIsRefusedBeforeMatching) {
  CHECK(test::make_stereo_pair(test::TextureParams{}, kW, kH, 16.0, 16.0, 0, &g_left, &g_right));
  StereoCalibration calib;  // focal 0, baseline 0
  StereoDepth sd;
  CHECK(sd.compute(g_left, g_right, grid_points(), calib, CameraMount{}, CaptureAngles{},
                   Span<StereoMatch>(g_out, kGridPoints)) == Status::kInvalidArgument);
  calib.focal_px = 400.0;
  calib.baseline_mm = std::numeric_limits<double>::infinity();
  CHECK(sd.compute(g_left, g_right, grid_points(), calib, CameraMount{}, CaptureAngles{},
                   Span<StereoMatch>(g_out, kGridPoints)) == Status::kNonFiniteInput);
  LONGS_EQUAL(2, sd.counters().refused_calls);
  LONGS_EQUAL(0, sd.counters().keypoints);
}

TEST(StereoDepth, AStereoStepAllocatesNothing) {
  CHECK(test::make_stereo_pair(test::TextureParams{9}, kW, kH, 9.5, 22.0, 100, &g_left, &g_right));
  StereoCalibration calib;
  calib.focal_px = 400.0;
  calib.cx_px = 160.0;
  calib.cy_px = 120.0;
  calib.baseline_mm = 120.0;
  CameraMount mount;
  mount.height_mm = 1000.0;
  static StereoDepth sd(config_up_to(64));
  sd.reset_counters();
  const Span<const ImagePoint> pts = grid_points();
  test::HeapGuard guard;
  const Status s =
      sd.compute(g_left, g_right, pts, calib, mount, CaptureAngles{deg_to_rad(45.0), deg_to_rad(-10.0)},
                 Span<StereoMatch>(g_out, kGridPoints));
  const std::size_t allocations = guard.stop();
  CHECK(s == Status::kOk);
  LONGS_EQUAL(0, allocations);
  CHECK(sd.counters().matched >= pts.size() * 9 / 10);
}
