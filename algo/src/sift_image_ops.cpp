// Image operations of the SIFT scale space (see sift_image_ops.h): conversion, doubling, separable
// Gaussian blur (Eigen arrays over the rows: SSE on x86, NEON on aarch64), decimation.
#include "sift_image_ops.h"

#include <cmath>

#include "hybridloc/algo/eigen.h"
#include "hybridloc/algo/sift_config.h"

namespace hybridloc::algo::detail {

namespace {
using RowMap = Eigen::Map<Eigen::ArrayXf>;
using ConstRowMap = Eigen::Map<const Eigen::ArrayXf>;
}  // namespace

void convert_and_halve(const GrayImageRef& image, std::uint32_t halvings, FloatImage* dst) {
  const std::uint32_t w = image.width_px() >> halvings;
  const std::uint32_t h = image.height_px() >> halvings;
  dst->width_px = w;
  dst->height_px = h;
  const std::uint32_t block = 1u << halvings;
  const float scale = 1.0f / (255.0f * static_cast<float>(block * block));
  for (std::uint32_t y = 0; y < h; ++y) {
    float* out = dst->row(y);
    if (halvings == 0) {
      const std::uint8_t* in = image.row(y);
      for (std::uint32_t x = 0; x < w; ++x) out[x] = static_cast<float>(in[x]) * scale;
      continue;
    }
    for (std::uint32_t x = 0; x < w; ++x) out[x] = 0.0f;
    for (std::uint32_t dy = 0; dy < block; ++dy) {
      const std::uint8_t* in = image.row(y * block + dy);
      for (std::uint32_t x = 0; x < w; ++x) {
        std::uint32_t sum = 0;
        for (std::uint32_t dx = 0; dx < block; ++dx) sum += in[x * block + dx];
        out[x] += static_cast<float>(sum);
      }
    }
    for (std::uint32_t x = 0; x < w; ++x) out[x] *= scale;
  }
}

void upsample2(const FloatImage& src, FloatImage* dst) {
  const std::uint32_t w = src.width_px;
  const std::uint32_t h = src.height_px;
  dst->width_px = 2 * w;
  dst->height_px = 2 * h;
  for (std::uint32_t y = 0; y < h; ++y) {
    const float* a = src.row(y);
    const float* b = src.row(y + 1 < h ? y + 1 : y);
    float* even = dst->row(2 * y);
    float* odd = dst->row(2 * y + 1);
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::uint32_t x1 = x + 1 < w ? x + 1 : x;
      even[2 * x] = a[x];
      even[2 * x + 1] = 0.5f * (a[x] + a[x1]);
      odd[2 * x] = 0.5f * (a[x] + b[x]);
      odd[2 * x + 1] = 0.25f * (a[x] + a[x1] + b[x] + b[x1]);
    }
  }
}

void gaussian_blur(const FloatImage& src, float sigma_px, float* row, FloatImage* dst) {
  const std::uint32_t w = src.width_px;
  const std::uint32_t h = src.height_px;
  dst->width_px = w;
  dst->height_px = h;
  std::uint32_t radius = static_cast<std::uint32_t>(std::ceil(4.0f * sigma_px));
  if (radius < 1) radius = 1;
  if (radius > kSiftMaxKernelRadiusPx) radius = kSiftMaxKernelRadiusPx;
  float weight[kSiftMaxKernelRadiusPx + 1];
  float sum = 0.0f;
  for (std::uint32_t k = 0; k <= radius; ++k) {
    weight[k] = std::exp(-0.5f * static_cast<float>(k * k) / (sigma_px * sigma_px));
    sum += k == 0 ? weight[k] : 2.0f * weight[k];
  }
  for (std::uint32_t k = 0; k <= radius; ++k) weight[k] /= sum;

  const Eigen::Index n = static_cast<Eigen::Index>(w);
  const std::uint32_t pad = radius;
  for (std::uint32_t y = 0; y < h; ++y) {
    // Vertical pass into the padded row (edges replicated by clamping the row index).
    RowMap acc(row + pad, n);
    acc = weight[0] * ConstRowMap(src.row(y), n);
    for (std::uint32_t k = 1; k <= radius; ++k) {
      const std::uint32_t up = y >= k ? y - k : 0;
      const std::uint32_t down = y + k < h ? y + k : h - 1;
      acc += weight[k] * (ConstRowMap(src.row(up), n) + ConstRowMap(src.row(down), n));
    }
    const float left = row[pad];
    const float right = row[pad + w - 1];
    for (std::uint32_t k = 1; k <= pad; ++k) {
      row[pad - k] = left;
      row[pad + w - 1 + k] = right;
    }
    // Horizontal pass.
    RowMap out(dst->row(y), n);
    out = weight[0] * ConstRowMap(row + pad, n);
    for (std::uint32_t k = 1; k <= radius; ++k)
      out += weight[k] * (ConstRowMap(row + pad - k, n) + ConstRowMap(row + pad + k, n));
  }
}

void decimate2(const FloatImage& src, FloatImage* dst) {
  const std::uint32_t w = src.width_px / 2;
  const std::uint32_t h = src.height_px / 2;
  dst->width_px = w;
  dst->height_px = h;
  for (std::uint32_t y = 0; y < h; ++y) {
    const float* in = src.row(2 * y);
    float* out = dst->row(y);
    for (std::uint32_t x = 0; x < w; ++x) out[x] = in[2 * x];
  }
}

}  // namespace hybridloc::algo::detail
