// Per-keypoint SIFT computations on one Gaussian level (see sift_descriptors.h): dominant
// orientations, SIFT-128 and the PCA-SIFT gradient vector. Gaussian window weights are separable
// (the window is isotropic, so a rotation does not change them) and tabulated once per keypoint.
#include "sift_descriptors.h"

#include <cmath>

#include "hybridloc/base/math.h"

namespace hybridloc::algo::detail {

namespace {

constexpr float kPi = static_cast<float>(::hybridloc::kPi);
constexpr float kTwoPi = 6.28318530717959f;
constexpr int kMaxWindowRadiusPx = 96;

inline int round_int(float v) {
  return static_cast<int>(std::floor(v + 0.5f));
}

inline int clamp_int(int v, int lo, int hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

inline float bilinear(const FloatImage& img, float x, float y) {
  const float max_x = static_cast<float>(img.width_px - 1);
  const float max_y = static_cast<float>(img.height_px - 1);
  x = x < 0.0f ? 0.0f : (x > max_x ? max_x : x);
  y = y < 0.0f ? 0.0f : (y > max_y ? max_y : y);
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const int x1 = x0 + 1 < static_cast<int>(img.width_px) ? x0 + 1 : x0;
  const int y1 = y0 + 1 < static_cast<int>(img.height_px) ? y0 + 1 : y0;
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const float* r0 = img.row(static_cast<std::uint32_t>(y0));
  const float* r1 = img.row(static_cast<std::uint32_t>(y1));
  const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

}  // namespace

float fast_atan2(float y, float x) {
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  const float hi = ax > ay ? ax : ay;
  if (hi == 0.0f) return 0.0f;
  const float a = (ax > ay ? ay : ax) / hi;
  const float s = a * a;
  // Minimax fit of atan(a) on [0, 1].
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax) r = 0.5f * kPi - r;
  if (x < 0.0f) r = kPi - r;
  return y < 0.0f ? -r : r;
}

std::uint32_t dominant_orientations(const FloatImage& level, float x, float y, float sigma_px,
                                    float* angles_rad, std::uint32_t max_angles) {
  constexpr int kBins = static_cast<int>(kSiftOrientationBins);
  const float window_sigma = 1.5f * sigma_px;
  const int radius = clamp_int((round_int(3.0f * window_sigma)), 1, kMaxWindowRadiusPx);
  float ex[kMaxWindowRadiusPx + 1];
  for (int k = 0; k <= radius; ++k)
    ex[k] = std::exp(-static_cast<float>(k * k) / (2.0f * window_sigma * window_sigma));
  float raw[kBins] = {};
  const int cx = (round_int(x));
  const int cy = (round_int(y));
  const int w = static_cast<int>(level.width_px);
  const int h = static_cast<int>(level.height_px);
  const float to_bin = static_cast<float>(kBins) / kTwoPi;
  for (int j = -radius; j <= radius; ++j) {
    const int yy = cy + j;
    if (yy < 1 || yy >= h - 1) continue;
    const float* up = level.row(static_cast<std::uint32_t>(yy - 1));
    const float* mid = level.row(static_cast<std::uint32_t>(yy));
    const float* down = level.row(static_cast<std::uint32_t>(yy + 1));
    const float wy = ex[j < 0 ? -j : j];
    for (int i = -radius; i <= radius; ++i) {
      const int xx = cx + i;
      if (xx < 1 || xx >= w - 1) continue;
      const float dx = mid[xx + 1] - mid[xx - 1];
      const float dy = down[xx] - up[xx];
      const float mag = std::sqrt(dx * dx + dy * dy);
      int bin = (round_int(fast_atan2(dy, dx) * to_bin));
      bin = bin < 0 ? bin + kBins : (bin >= kBins ? bin - kBins : bin);
      raw[bin] += wy * ex[i < 0 ? -i : i] * mag;
    }
  }
  // Circular smoothing with the binomial kernel [1 4 6 4 1] / 16.
  float hist[kBins];
  float highest = 0.0f;
  for (int b = 0; b < kBins; ++b) {
    const float v = (raw[(b + kBins - 2) % kBins] + raw[(b + 2) % kBins]) * (1.0f / 16.0f) +
                    (raw[(b + kBins - 1) % kBins] + raw[(b + 1) % kBins]) * (4.0f / 16.0f) +
                    raw[b] * (6.0f / 16.0f);
    hist[b] = v;
    if (v > highest) highest = v;
  }
  if (highest <= 0.0f) return 0;
  std::uint32_t n = 0;
  for (int b = 0; b < kBins && n < max_angles; ++b) {
    const float left = hist[(b + kBins - 1) % kBins];
    const float right = hist[(b + 1) % kBins];
    const float c = hist[b];
    if (c > left && c > right && c >= 0.8f * highest) {
      const float offset = 0.5f * (left - right) / (left - 2.0f * c + right);
      float angle = (static_cast<float>(b) + offset) * (kTwoPi / static_cast<float>(kBins));
      if (angle < 0.0f) angle += kTwoPi;
      if (angle >= kTwoPi) angle -= kTwoPi;
      angles_rad[n++] = angle;
    }
  }
  return n;
}

namespace {

constexpr int kCells = static_cast<int>(kSiftCells);
constexpr int kCellBins = static_cast<int>(kSiftCellBins);
// Orientation histograms of the kCells x kCells cells with a border of one cell on every side
// (the trilinear spread of samples next to the grid lands there and is dropped).
using CellHistograms = float[kCells + 2][kCells + 2][kCellBins];

// Radius of the SIFT-128 sample window (pixels) for cells of cell_px; ex[k], k <= radius, is the
// Gaussian window weight at k pixels from the centre along one axis.
int descriptor_window(float cell_px, float* ex) {
  constexpr int kD = kCells;
  const int radius = clamp_int((round_int(cell_px * 1.41421356f * (kD + 1) * 0.5f)), 1, kMaxWindowRadiusPx);
  // exp(-(rx^2 + ry^2) / (2 (d/2)^2)) in cell units = exp(-(i^2 + j^2) / (2 (d/2 * cell)^2)).
  const float window = 0.5f * static_cast<float>(kD) * cell_px;
  for (int k = 0; k <= radius; ++k) ex[k] = std::exp(-static_cast<float>(k * k) / (2.0f * window * window));
  return radius;
}

// Adds the weighted gradient of every window sample around (x, y), rotated by angle_rad, to the
// histograms, spread trilinearly over the two nearest rows, columns and orientation bins.
void accumulate_cells(const FloatImage& level, float x, float y, float cell_px, float angle_rad, int radius,
                      const float* ex, CellHistograms& hist) {
  constexpr int kD = kCells;
  constexpr int kO = kCellBins;
  const float cos_t = std::cos(angle_rad) / cell_px;
  const float sin_t = std::sin(angle_rad) / cell_px;
  const int cx = (round_int(x));
  const int cy = (round_int(y));
  const float fx = x - static_cast<float>(cx);
  const float fy = y - static_cast<float>(cy);
  const int w = static_cast<int>(level.width_px);
  const int h = static_cast<int>(level.height_px);
  const float half = 0.5f * static_cast<float>(kD) - 0.5f;
  const float to_bin = static_cast<float>(kO) / kTwoPi;
  for (int j = -radius; j <= radius; ++j) {
    const int yy = cy + j;
    if (yy < 1 || yy >= h - 1) continue;
    const float* up = level.row(static_cast<std::uint32_t>(yy - 1));
    const float* mid = level.row(static_cast<std::uint32_t>(yy));
    const float* down = level.row(static_cast<std::uint32_t>(yy + 1));
    const float dj = static_cast<float>(j) - fy;
    const float wy = ex[j < 0 ? -j : j];
    for (int i = -radius; i <= radius; ++i) {
      const int xx = cx + i;
      if (xx < 1 || xx >= w - 1) continue;
      const float di = static_cast<float>(i) - fx;
      const float rx = cos_t * di + sin_t * dj;
      const float ry = -sin_t * di + cos_t * dj;
      const float rbin = ry + half;
      const float cbin = rx + half;
      if (rbin <= -1.0f || rbin >= static_cast<float>(kD) || cbin <= -1.0f || cbin >= static_cast<float>(kD))
        continue;
      const float dx = mid[xx + 1] - mid[xx - 1];
      const float dy = down[xx] - up[xx];
      const float mag = std::sqrt(dx * dx + dy * dy) * wy * ex[i < 0 ? -i : i];
      float rel = fast_atan2(dy, dx) - angle_rad;
      while (rel < 0.0f) rel += kTwoPi;
      while (rel >= kTwoPi) rel -= kTwoPi;
      const float obin = rel * to_bin;
      const int r0 = static_cast<int>(std::floor(rbin));
      const int c0 = static_cast<int>(std::floor(cbin));
      const int o0 = static_cast<int>(obin);
      const float fr = rbin - static_cast<float>(r0);
      const float fc = cbin - static_cast<float>(c0);
      const float fo = obin - static_cast<float>(o0);
      const int oa = o0 % kO;
      const int ob = (o0 + 1) % kO;
      for (int dr = 0; dr < 2; ++dr) {
        const float vr = mag * (dr == 0 ? 1.0f - fr : fr);
        for (int dc = 0; dc < 2; ++dc) {
          const float vrc = vr * (dc == 0 ? 1.0f - fc : fc);
          float* cell = hist[r0 + 1 + dr][c0 + 1 + dc];
          cell[oa] += vrc * (1.0f - fo);
          cell[ob] += vrc * fo;
        }
      }
    }
  }
}

// The inner cells of hist into out, normalized, clamped at 0.2 and normalized again (all zero
// when the window has no gradient).
void normalize_descriptor(const CellHistograms& hist, Sift128Descriptor* out) {
  constexpr int kD = kCells;
  constexpr int kO = kCellBins;
  float norm2 = 0.0f;
  for (int r = 0; r < kD; ++r)
    for (int c = 0; c < kD; ++c)
      for (int o = 0; o < kO; ++o) {
        const float v = hist[r + 1][c + 1][o];
        out->v[(r * kD + c) * kO + o] = v;
        norm2 += v * v;
      }
  if (norm2 <= 0.0f) {
    for (float& v : out->v) v = 0.0f;
    return;
  }
  const float clamp = 0.2f * std::sqrt(norm2);
  norm2 = 0.0f;
  for (float& v : out->v) {
    if (v > clamp) v = clamp;
    norm2 += v * v;
  }
  const float inv = 1.0f / std::sqrt(norm2);
  for (float& v : out->v) v *= inv;
}

}  // namespace

void sift128_descriptor(const FloatImage& level, float x, float y, float sigma_px, float angle_rad,
                        Sift128Descriptor* out) {
  const float cell_px = 3.0f * sigma_px;
  float ex[kMaxWindowRadiusPx + 1];
  const int radius = descriptor_window(cell_px, ex);
  CellHistograms hist = {};
  accumulate_cells(level, x, y, cell_px, angle_rad, radius, ex, hist);
  normalize_descriptor(hist, out);
}

void pca_gradient_vector(const FloatImage& level, float x, float y, float sigma_px, float angle_rad,
                         float* gradient) {
  constexpr int kSide = static_cast<int>(kPcaPatchSidePx);
  constexpr int kInner = static_cast<int>(kPcaGradientSidePx);
  constexpr float kHalf = 0.5f * static_cast<float>(kSide - 1);
  float patch[kSide][kSide];
  const float spacing = kPcaPatchSupportSigmas * sigma_px / static_cast<float>(kSide - 1);
  const float c = std::cos(angle_rad) * spacing;
  const float s = std::sin(angle_rad) * spacing;
  for (int v = 0; v < kSide; ++v) {
    const float dv = static_cast<float>(v) - kHalf;
    for (int u = 0; u < kSide; ++u) {
      const float du = static_cast<float>(u) - kHalf;
      patch[v][u] = bilinear(level, x + c * du - s * dv, y + s * du + c * dv);
    }
  }
  // Gaussian window of half the patch side (as SIFT-128's), tabulated per row and column.
  float window[kSide];
  const float window_sigma = kPcaWindowSigmaPatches * static_cast<float>(kSide - 1);
  for (int k = 0; k < kSide; ++k) {
    const float d = static_cast<float>(k) - kHalf;
    window[k] = std::exp(-d * d / (2.0f * window_sigma * window_sigma));
  }
  float norm2 = 0.0f;
  float* gx = gradient;
  float* gy = gradient + kInner * kInner;
  for (int v = 1; v <= kInner; ++v) {
    for (int u = 1; u <= kInner; ++u) {
      const float wgt = window[v] * window[u];
      const float a = (patch[v][u + 1] - patch[v][u - 1]) * wgt;
      const float b = (patch[v + 1][u] - patch[v - 1][u]) * wgt;
      *gx++ = a;
      *gy++ = b;
      norm2 += a * a + b * b;
    }
  }
  if (norm2 <= 0.0f) return;
  const float inv = 1.0f / std::sqrt(norm2);
  for (std::size_t i = 0; i < kPcaGradientDim; ++i) gradient[i] *= inv;
}

}  // namespace hybridloc::algo::detail
