// Synthetic rectified stereo pairs with a known disparity, for the stereo depth tests in
// tests/algo (they run on aarch64 too, so no picture files): a smooth random texture f(x, y)
// (a sum of sinusoids, continuous, so a half-pixel shift is exact) seen by the left eye, and
// right(x, y) = f(x + d(y), y), a fronto-parallel surface per row band.
#pragma once

#include <cstdint>

#include "hybridloc/base/gray_image.h"

namespace hybridloc::test {

struct TextureParams {
  std::uint64_t seed = 1;
  int components = 32;  // at most 128
  double min_wavelength_px = 8.0;
  double max_wavelength_px = 40.0;
};

// f(x, y) in [0, 255] (not rounded).
double texture_value(const TextureParams& t, double x_px, double y_px);

// Left = f, right = f shifted by disparity_top_px in rows y < split_row and by
// disparity_bottom_px below. Both images get width x height; false when they do not fit.
bool make_stereo_pair(const TextureParams& t, std::uint32_t width_px, std::uint32_t height_px,
                      double disparity_top_px, double disparity_bottom_px, std::uint32_t split_row,
                      GrayImageRef* left, GrayImageRef* right);

// Vertical stripes of the given period (a texture every disparity a period apart matches).
bool make_striped_pair(std::uint32_t width_px, std::uint32_t height_px, int period_px, int disparity_px,
                       GrayImageRef* left, GrayImageRef* right);

}  // namespace hybridloc::test
