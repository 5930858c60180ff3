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
  // Pixel centres: dst pixel x lies at src x / 2 - 0.25, so every dst pixel takes 3/4 of its nearest
  // src pixel and 1/4 of the next one in each direction (a uniform blur, unlike copying even pixels).
  const std::uint32_t w = src.width_px;
  const std::uint32_t h = src.height_px;
  dst->width_px = 2 * w;
  dst->height_px = 2 * h;
  for (std::uint32_t y = 0; y < h; ++y) {
    const float* mid = src.row(y);
    const float* up = src.row(y > 0 ? y - 1 : 0);
    const float* down = src.row(y + 1 < h ? y + 1 : y);
    float* even = dst->row(2 * y);
    float* odd = dst->row(2 * y + 1);
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::uint32_t xl = x > 0 ? x - 1 : 0;
      const std::uint32_t xr = x + 1 < w ? x + 1 : x;
      // Columns at x - 1/4 and x + 1/4 of the rows above/below blended at y -/+ 1/4.
      const float m_l = 0.75f * mid[x] + 0.25f * mid[xl];
      const float m_r = 0.75f * mid[x] + 0.25f * mid[xr];
      const float u_l = 0.75f * up[x] + 0.25f * up[xl];
      const float u_r = 0.75f * up[x] + 0.25f * up[xr];
      const float d_l = 0.75f * down[x] + 0.25f * down[xl];
      const float d_r = 0.75f * down[x] + 0.25f * down[xr];
      even[2 * x] = 0.75f * m_l + 0.25f * u_l;
      even[2 * x + 1] = 0.75f * m_r + 0.25f * u_r;
      odd[2 * x] = 0.75f * m_l + 0.25f * d_l;
      odd[2 * x + 1] = 0.75f * m_r + 0.25f * d_r;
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
    // Taps in pairs: one pass over the accumulator row per two taps.
    auto pair = [&](std::uint32_t j) {
      const std::uint32_t up = y >= j ? y - j : 0;
      const std::uint32_t down = y + j < h ? y + j : h - 1;
      return weight[j] * (ConstRowMap(src.row(up), n) + ConstRowMap(src.row(down), n));
    };
    RowMap acc(row + pad, n);
    std::uint32_t tap = 1;
    if (radius % 2 == 1) {
      acc = weight[0] * ConstRowMap(src.row(y), n) + pair(1);
      tap = 2;
    } else {
      acc = weight[0] * ConstRowMap(src.row(y), n);
    }
    for (; tap + 1 <= radius; tap += 2) acc += pair(tap) + pair(tap + 1);
    const float left = row[pad];
    const float right = row[pad + w - 1];
    for (std::uint32_t k = 1; k <= pad; ++k) {
      row[pad - k] = left;
      row[pad + w - 1 + k] = right;
    }
    // Horizontal pass.
    RowMap out(dst->row(y), n);
    auto hpair = [&](std::uint32_t t) {
      return weight[t] * (ConstRowMap(row + pad - t, n) + ConstRowMap(row + pad + t, n));
    };
    std::uint32_t t = 1;
    if (radius % 2 == 1) {
      out = weight[0] * ConstRowMap(row + pad, n) + hpair(1);
      t = 2;
    } else {
      out = weight[0] * ConstRowMap(row + pad, n);
    }
    for (; t + 1 <= radius; t += 2) out += hpair(t) + hpair(t + 1);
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
