// Rectification map (built once) and bilinear fixed-point remap.
#include "hybridloc/hal/rectifier.h"

#include <algorithm>
#include <cmath>

namespace hybridloc::hal {
namespace {

constexpr std::int32_t kOne = 1 << kRectifyFracBits;
constexpr std::int32_t kFracMask = kOne - 1;
constexpr double kOrthonormalTolerance = 1e-6;

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

bool valid_intrinsics(const PinholeIntrinsics& k) {
  return finite_positive(k.fx_px) && finite_positive(k.fy_px) && std::isfinite(k.cx_px) &&
         std::isfinite(k.cy_px);
}

bool orthonormal(const double* r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double dot = r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] + r[3 * i + 2] * r[3 * j + 2];
      if (!std::isfinite(dot) || std::fabs(dot - (i == j ? 1.0 : 0.0)) > kOrthonormalTolerance) return false;
    }
  }
  return true;
}

}  // namespace

Status Rectifier::build(const RectifyParams& p) {
  width_px_ = 0;
  height_px_ = 0;
  outside_px_ = 0;
  if (!valid_intrinsics(p.camera) || !valid_intrinsics(p.rectified) || !orthonormal(p.R_rect_from_cam)) {
    return Status::kInvalidArgument;
  }
  const RadialTangentialDistortion& d = p.distortion;
  if (!std::isfinite(d.k1) || !std::isfinite(d.k2) || !std::isfinite(d.p1) || !std::isfinite(d.p2) ||
      !std::isfinite(d.k3)) {
    return Status::kInvalidArgument;
  }
  if (p.width_px == 0 || p.height_px == 0 || p.width_px > kCameraMaxEyeWidthPx ||
      p.height_px > kCameraMaxEyeHeightPx) {
    return Status::kInvalidArgument;
  }
  if (static_cast<std::size_t>(p.width_px) * p.height_px > capacity_px_) return Status::kCapacityExceeded;

  const double* r = p.R_rect_from_cam;
  const double max_x = static_cast<double>(p.width_px - 1);
  const double max_y = static_cast<double>(p.height_px - 1);
  std::size_t outside = 0;
  RemapEntry* out = map_;
  for (std::uint32_t v = 0; v < p.height_px; ++v) {
    for (std::uint32_t u = 0; u < p.width_px; ++u, ++out) {
      // Ray in the rectified frame, then into the camera frame with R^T.
      const double xr = (u - p.rectified.cx_px) / p.rectified.fx_px;
      const double yr = (v - p.rectified.cy_px) / p.rectified.fy_px;
      const double X = r[0] * xr + r[3] * yr + r[6];
      const double Y = r[1] * xr + r[4] * yr + r[7];
      const double Z = r[2] * xr + r[5] * yr + r[8];
      *out = RemapEntry{};
      if (!(Z > 1e-9)) {
        ++outside;
        continue;
      }
      const double x = X / Z;
      const double y = Y / Z;
      const double r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
      const double xd = x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x);
      const double yd = y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
      const double su = p.camera.fx_px * xd + p.camera.cx_px;
      const double sv = p.camera.fy_px * yd + p.camera.cy_px;
      // Half a fixed-point step of slack at the borders: the same map computed with
      // and without fused multiply-add (aarch64 contracts by default) differs by ulps.
      const double slack = 0.5 / kOne;
      if (!(su >= -slack && su <= max_x + slack && sv >= -slack && sv <= max_y + slack)) {
        ++outside;
        continue;
      }
      out->x_q = static_cast<std::int32_t>(std::lround(std::clamp(su, 0.0, max_x) * kOne));
      out->y_q = static_cast<std::int32_t>(std::lround(std::clamp(sv, 0.0, max_y) * kOne));
    }
  }
  width_px_ = p.width_px;
  height_px_ = p.height_px;
  outside_px_ = outside;
  return Status::kOk;
}

Status Rectifier::apply(const GrayImageRef& src, GrayImageRef& dst, std::uint8_t fill) const {
  if (!built() || src.width_px() != width_px_ || src.height_px() != height_px_)
    return Status::kInvalidArgument;
  if (src.data() == dst.data()) return Status::kInvalidArgument;
  HL_TRY(dst.set_size(width_px_, height_px_));
  const std::uint32_t w = width_px_;
  const std::uint8_t* s = src.data();
  const RemapEntry* m = map_;
  std::uint8_t* o = dst.data();
  const std::size_t n = static_cast<std::size_t>(w) * height_px_;
  for (std::size_t i = 0; i < n; ++i) {
    const RemapEntry e = m[i];
    if (e.x_q < 0) {
      o[i] = fill;
      continue;
    }
    const std::uint32_t x0 = static_cast<std::uint32_t>(e.x_q >> kRectifyFracBits);
    const std::uint32_t y0 = static_cast<std::uint32_t>(e.y_q >> kRectifyFracBits);
    const std::int32_t fx = e.x_q & kFracMask;
    const std::int32_t fy = e.y_q & kFracMask;
    // build() keeps coordinates within [0, size - 1]: the +1 neighbour exists unless the weight is 0.
    const std::uint32_t x1 = x0 + 1 < w ? x0 + 1 : x0;
    const std::uint32_t y1 = y0 + 1 < height_px_ ? y0 + 1 : y0;
    const std::uint8_t* r0 = s + static_cast<std::size_t>(y0) * w;
    const std::uint8_t* r1 = s + static_cast<std::size_t>(y1) * w;
    const std::int32_t top = r0[x0] * (kOne - fx) + r0[x1] * fx;
    const std::int32_t bottom = r1[x0] * (kOne - fx) + r1[x1] * fx;
    const std::int32_t value =
        (top * (kOne - fy) + bottom * fy + (1 << (2 * kRectifyFracBits - 1))) >> (2 * kRectifyFracBits);
    o[i] = static_cast<std::uint8_t>(value);
  }
  return Status::kOk;
}

Status rectify_stereo(const Rectifier& left, const Rectifier& right, const StereoFrameRef& in,
                      StereoFrameRef& out, std::uint8_t fill) {
  HL_TRY(left.apply(in.left(), out.left(), fill));
  HL_TRY(right.apply(in.right(), out.right(), fill));
  out.stamp_us = in.stamp_us;
  out.sequence = in.sequence;
  return Status::kOk;
}

}  // namespace hybridloc::hal
