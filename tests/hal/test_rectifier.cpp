#include "hybridloc/hal/rectifier.h"

#include <cmath>
#include <cstdlib>

#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

constexpr std::uint32_t kW = 160;
constexpr std::uint32_t kH = 160;
StaticRectifier<kW, kH> g_rectifier;
GrayImage<kW, kH> g_src;
GrayImage<kW, kH> g_dst;

RectifyParams plain_params(std::uint32_t w, std::uint32_t h, double f_px) {
  RectifyParams p;
  p.camera = PinholeIntrinsics{f_px, f_px, (w - 1) / 2.0, (h - 1) / 2.0};
  p.rectified = p.camera;
  p.width_px = w;
  p.height_px = h;
  return p;
}

void fill_gradient(GrayImageRef& img, std::uint32_t w, std::uint32_t h) {
  CHECK(ok(img.set_size(w, h)));
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) img.at(x, y) = static_cast<std::uint8_t>((7 * x + 13 * y) & 0xFF);
}

void fill_black_with_markers(GrayImageRef& img, std::uint32_t w, std::uint32_t h) {
  CHECK(ok(img.set_size(w, h)));
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) img.at(x, y) = 0;
  img.at(40, 10) = 200;
  img.at(41, 10) = 100;  // a second marker breaks the symmetry
  img.at(20, 30) = 250;
}

constexpr double kSquarePx = 16.0;

std::uint8_t checker(double u_px, double v_px) {
  const long cu = static_cast<long>(std::floor(u_px / kSquarePx));
  const long cv = static_cast<long>(std::floor(v_px / kSquarePx));
  return ((cu + cv) & 1) != 0 ? 255 : 0;
}

double edge_distance(double coord_px) {
  const double m = std::fmod(coord_px, kSquarePx);
  return m < kSquarePx - m ? m : kSquarePx - m;
}

// A checkerboard seen through barrel distortion: each source pixel shows the board at its
// undistorted position (the distortion inverted by fixed-point iteration).
void render_distorted_checker(const RectifyParams& p, GrayImageRef& img) {
  CHECK(ok(img.set_size(p.width_px, p.height_px)));
  const RadialTangentialDistortion& d = p.distortion;
  for (std::uint32_t v = 0; v < p.height_px; ++v) {
    for (std::uint32_t u = 0; u < p.width_px; ++u) {
      const double xd = (u - p.camera.cx_px) / p.camera.fx_px;
      const double yd = (v - p.camera.cy_px) / p.camera.fy_px;
      double x = xd;
      double y = yd;
      for (int i = 0; i < 50; ++i) {
        const double r2 = x * x + y * y;
        const double radial = 1.0 + r2 * (d.k1 + r2 * d.k2);
        x = xd / radial;
        y = yd / radial;
      }
      img.at(u, v) = checker(p.camera.fx_px * x + p.camera.cx_px, p.camera.fy_px * y + p.camera.cy_px);
    }
  }
}

// Pixels far (> 1.5 px) from a square edge whose value differs from the ideal board by > 40.
double mismatch_fraction(const GrayImageRef& img, const Rectifier& r) {
  std::size_t considered = 0;
  std::size_t wrong = 0;
  for (std::uint32_t v = 0; v < img.height_px(); ++v) {
    for (std::uint32_t u = 0; u < img.width_px(); ++u) {
      if (r.map()[v * img.width_px() + u].x_q < 0) continue;
      if (edge_distance(u) <= 1.5 || edge_distance(v) <= 1.5) continue;
      ++considered;
      if (std::abs(static_cast<int>(img.at(u, v)) - checker(u, v)) > 40) ++wrong;
    }
  }
  return considered == 0 ? 1.0 : static_cast<double>(wrong) / static_cast<double>(considered);
}

}  // namespace

TEST_GROUP(Rectifier){};

TEST(Rectifier, IdentityMapReproducesTheImage) {
  const RectifyParams p = plain_params(64, 48, 50.0);
  CHECK(ok(g_rectifier.build(p)));
  LONGS_EQUAL(0, g_rectifier.outside_px());
  fill_gradient(g_src, 64, 48);
  test::HeapGuard guard;
  const Status s = g_rectifier.apply(g_src, g_dst);
  LONGS_EQUAL(0, guard.stop());
  CHECK(ok(s));
  LONGS_EQUAL(64, g_dst.width_px());
  LONGS_EQUAL(48, g_dst.height_px());
  for (std::uint32_t y = 0; y < 48; ++y)
    for (std::uint32_t x = 0; x < 64; ++x) LONGS_EQUAL(g_src.at(x, y), g_dst.at(x, y));
}

TEST(Rectifier, ShiftedPrincipalPointMovesThePattern) {
  RectifyParams p = plain_params(64, 48, 50.0);
  p.rectified.cx_px += 5.0;  // output (u, v) shows source (u - 5, v + 2)
  p.rectified.cy_px -= 2.0;
  CHECK(ok(g_rectifier.build(p)));
  fill_black_with_markers(g_src, 64, 48);
  CHECK(ok(g_rectifier.apply(g_src, g_dst, 7)));
  LONGS_EQUAL(200, g_dst.at(45, 8));
  LONGS_EQUAL(100, g_dst.at(46, 8));
  LONGS_EQUAL(250, g_dst.at(25, 28));
  LONGS_EQUAL(0, g_dst.at(40, 10));
  LONGS_EQUAL(7, g_dst.at(2, 20));   // source x = -3: outside, filled
  LONGS_EQUAL(7, g_dst.at(30, 47));  // source y = 49: outside
  LONGS_EQUAL(5 * 48 + 2 * 64 - 5 * 2, g_rectifier.outside_px());
}

TEST(Rectifier, QuarterTurnRotationMovesMarkersToTheRotatedPlaces) {
  RectifyParams p = plain_params(64, 64, 40.0);
  // Rotation of +90 deg about the optical axis: a source point (xs, ys) appears at (-ys, xs).
  const double rz[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) p.R_rect_from_cam[i] = rz[i];
  CHECK(ok(g_rectifier.build(p)));
  LONGS_EQUAL(0, g_rectifier.outside_px());
  fill_black_with_markers(g_src, 64, 64);
  CHECK(ok(g_rectifier.apply(g_src, g_dst)));
  // Source (us, vs) -> output (63 - vs, us).
  LONGS_EQUAL(200, g_dst.at(53, 40));
  LONGS_EQUAL(100, g_dst.at(53, 41));
  LONGS_EQUAL(250, g_dst.at(33, 20));
  LONGS_EQUAL(0, g_dst.at(40, 10));
}

TEST(Rectifier, HalfPixelShiftInterpolatesBilinearly) {
  RectifyParams p = plain_params(64, 48, 50.0);
  p.rectified.cx_px -= 0.5;  // output u samples source u + 0.5
  CHECK(ok(g_rectifier.build(p)));
  fill_black_with_markers(g_src, 64, 48);
  CHECK(ok(g_rectifier.apply(g_src, g_dst)));
  LONGS_EQUAL(150, g_dst.at(40, 10));  // (200 + 100) / 2
  LONGS_EQUAL(100, g_dst.at(39, 10));  // (0 + 200) / 2
  LONGS_EQUAL(125, g_dst.at(20, 30));  // (250 + 0) / 2
}

TEST(Rectifier, StraightensARadiallyDistortedCheckerboard) {
  RectifyParams p = plain_params(kW, kH, 120.0);
  p.distortion.k1 = -0.25;
  p.distortion.k2 = 0.05;
  render_distorted_checker(p, g_src);

  // Without correction the board is visibly bent away from the centre.
  RectifyParams none = p;
  none.distortion = RadialTangentialDistortion{};
  CHECK(ok(g_rectifier.build(none)));
  CHECK(ok(g_rectifier.apply(g_src, g_dst)));
  const double before = mismatch_fraction(g_dst, g_rectifier);
  CHECK_TEXT(before > 0.10, "the distortion must be visible");

  CHECK(ok(g_rectifier.build(p)));
  CHECK(ok(g_rectifier.apply(g_src, g_dst)));
  const double after = mismatch_fraction(g_dst, g_rectifier);
  CHECK_TEXT(after < 0.002, "rectified board is straight away from the square edges");
  // Barrel distortion pulls the corners in: the rectified corner comes from about 14 px inside.
  LONGS_EQUAL(0, g_rectifier.outside_px());
  CHECK(g_rectifier.map()[0].x_q > (10 << kRectifyFracBits));
  CHECK(g_rectifier.map()[0].y_q < (20 << kRectifyFracBits));
}

TEST(Rectifier, RejectsBadParametersAndSizes) {
  RectifyParams p = plain_params(64, 48, 50.0);
  p.R_rect_from_cam[0] = 2.0;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument), static_cast<int>(g_rectifier.build(p)));
  CHECK_FALSE(g_rectifier.built());
  p = plain_params(64, 48, 0.0);
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument), static_cast<int>(g_rectifier.build(p)));
  p = plain_params(64, 48, 50.0);
  p.distortion.k1 = std::nan("");
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument), static_cast<int>(g_rectifier.build(p)));
  p = plain_params(kW + 2, kH, 50.0);
  LONGS_EQUAL(static_cast<int>(Status::kCapacityExceeded), static_cast<int>(g_rectifier.build(p)));
  // apply() before a successful build, and with a source of another size.
  fill_gradient(g_src, 64, 48);
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument), static_cast<int>(g_rectifier.apply(g_src, g_dst)));
  CHECK(ok(g_rectifier.build(plain_params(64, 48, 50.0))));
  fill_gradient(g_src, 32, 48);
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument), static_cast<int>(g_rectifier.apply(g_src, g_dst)));
  fill_gradient(g_src, 64, 48);
  GrayImage<8, 8> tiny;
  LONGS_EQUAL(static_cast<int>(Status::kBufferTooSmall), static_cast<int>(g_rectifier.apply(g_src, tiny)));
}
