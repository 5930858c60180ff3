// Image operations of the SIFT scale space (internal to algo; called by sift.cpp): 8-bit to float
// conversion with optional 2x2 halving and 2x upsampling, the separable Gaussian blur, and the 2:1
// decimation between octaves. Float images are row-packed, intensities in [0, 1].
#pragma once

#include <cstdint>

#include "hybridloc/base/gray_image.h"

namespace hybridloc::algo::detail {

struct FloatImage {
  float* data = nullptr;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  float* row(std::uint32_t y) const { return data + static_cast<std::size_t>(y) * width_px; }
};

// dst = image halved `halvings` times by 2x2 box averages (floor of the size), scaled to [0, 1].
// dst.data must hold (w >> halvings) * (h >> halvings) floats; sets dst's size.
void convert_and_halve(const GrayImageRef& image, std::uint32_t halvings, FloatImage* dst);

// dst (2w x 2h) = bilinear doubling of src: dst(x, y) samples src(x / 2 - 1/4, y / 2 - 1/4)
// (pixel areas halved, centres kept), edges replicated.
void upsample2(const FloatImage& src, FloatImage* dst);

// dst = src blurred by a Gaussian of sigma_px (separable, radius ceil(4 sigma) clamped to
// kSiftMaxKernelRadiusPx, edges replicated). row holds src.width + 2 * kSiftMaxKernelRadiusPx floats.
// dst must not alias src.
void gaussian_blur(const FloatImage& src, float sigma_px, float* row, FloatImage* dst);

// dst (w/2 x h/2) = every second pixel of src. dst may not alias src.
void decimate2(const FloatImage& src, FloatImage* dst);

}  // namespace hybridloc::algo::detail
