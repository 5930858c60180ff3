// Synthetic stereo pairs for the stereo depth tests (see synthetic_stereo.h).
#include "support/synthetic_stereo.h"

#include <cmath>
#include <vector>

namespace hybridloc::test {
namespace {

// SplitMix64: a small deterministic stream for the texture's parameters.
std::uint64_t next(std::uint64_t* s) {
  std::uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double uniform(std::uint64_t* s) {
  return static_cast<double>(next(s) >> 11) * (1.0 / 9007199254740992.0);
}

std::uint8_t to_gray(double v) {
  const double r = std::floor(v + 0.5);
  return static_cast<std::uint8_t>(r < 0.0 ? 0.0 : (r > 255.0 ? 255.0 : r));
}

}  // namespace

namespace {

// The texture's sinusoids, drawn once per image from the seed.
constexpr int kMaxComponents = 128;
struct Components {
  int n = 0;
  double kx[kMaxComponents], ky[kMaxComponents], phase[kMaxComponents];
  double amplitude = 0.0;
};

Components draw_components(const TextureParams& t) {
  Components c;
  std::uint64_t s = t.seed;
  c.n = t.components < 1 ? 1 : (t.components > kMaxComponents ? kMaxComponents : t.components);
  // Each component's amplitude: a gray-level deviation of about 40 over the sum, rarely clipped.
  c.amplitude = 40.0 / std::sqrt(0.5 * static_cast<double>(c.n));
  for (int k = 0; k < c.n; ++k) {
    const double wl = t.min_wavelength_px + (t.max_wavelength_px - t.min_wavelength_px) * uniform(&s);
    const double dir = 2.0 * 3.14159265358979323846 * uniform(&s);
    const double w = 2.0 * 3.14159265358979323846 / wl;
    c.kx[k] = w * std::cos(dir);
    c.ky[k] = w * std::sin(dir);
    c.phase[k] = 2.0 * 3.14159265358979323846 * uniform(&s);
  }
  return c;
}

double value(const Components& c, double x_px, double y_px) {
  double v = 0.0;
  for (int k = 0; k < c.n; ++k) v += std::sin(c.kx[k] * x_px + c.ky[k] * y_px + c.phase[k]);
  const double out = 128.0 + c.amplitude * v;
  return out < 0.0 ? 0.0 : (out > 255.0 ? 255.0 : out);
}

}  // namespace

double texture_value(const TextureParams& t, double x_px, double y_px) {
  return value(draw_components(t), x_px, y_px);
}

bool make_stereo_pair(const TextureParams& t, std::uint32_t width_px, std::uint32_t height_px,
                      double disparity_top_px, double disparity_bottom_px, std::uint32_t split_row,
                      GrayImageRef* left, GrayImageRef* right) {
  if (left == nullptr || right == nullptr) return false;
  if (left->set_size(width_px, height_px) != Status::kOk ||
      right->set_size(width_px, height_px) != Status::kOk) {
    return false;
  }
  // sin(kx x + ky y + p) = sin(kx x) cos(ky y + p) + cos(kx x) sin(ky y + p): tables of the x terms
  // for the left image and each shift, so a pixel costs multiply-adds only (fast under qemu too).
  const Components c = draw_components(t);
  const std::size_t w = width_px;
  std::vector<double> sx(3 * w * static_cast<std::size_t>(c.n)), cx(sx.size());
  const double shifts[3] = {0.0, disparity_top_px, disparity_bottom_px};
  for (std::size_t s = 0; s < 3; ++s) {
    for (int k = 0; k < c.n; ++k) {
      for (std::size_t x = 0; x < w; ++x) {
        const double a = c.kx[k] * (static_cast<double>(x) + shifts[s]);
        const std::size_t i = (s * static_cast<std::size_t>(c.n) + static_cast<std::size_t>(k)) * w + x;
        sx[i] = std::sin(a);
        cx[i] = std::cos(a);
      }
    }
  }
  double cy[kMaxComponents], sy[kMaxComponents];
  for (std::uint32_t y = 0; y < height_px; ++y) {
    for (int k = 0; k < c.n; ++k) {
      cy[k] = std::cos(c.ky[k] * y + c.phase[k]);
      sy[k] = std::sin(c.ky[k] * y + c.phase[k]);
    }
    const std::size_t shift = y < split_row ? 1 : 2;
    for (std::size_t x = 0; x < w; ++x) {
      double vl = 0.0, vr = 0.0;
      for (int k = 0; k < c.n; ++k) {
        const std::size_t il = static_cast<std::size_t>(k) * w + x;
        const std::size_t ir = (shift * static_cast<std::size_t>(c.n) + static_cast<std::size_t>(k)) * w + x;
        vl += sx[il] * cy[k] + cx[il] * sy[k];
        vr += sx[ir] * cy[k] + cx[ir] * sy[k];
      }
      left->at(static_cast<std::uint32_t>(x), y) = to_gray(128.0 + c.amplitude * vl);
      right->at(static_cast<std::uint32_t>(x), y) = to_gray(128.0 + c.amplitude * vr);
    }
  }
  return true;
}

bool make_striped_pair(std::uint32_t width_px, std::uint32_t height_px, int period_px, int disparity_px,
                       GrayImageRef* left, GrayImageRef* right) {
  if (left == nullptr || right == nullptr || period_px < 2) return false;
  if (left->set_size(width_px, height_px) != Status::kOk ||
      right->set_size(width_px, height_px) != Status::kOk) {
    return false;
  }
  for (std::uint32_t y = 0; y < height_px; ++y) {
    for (std::uint32_t x = 0; x < width_px; ++x) {
      const double phase = 2.0 * 3.14159265358979323846 / period_px;
      left->at(x, y) = to_gray(128.0 + 100.0 * std::sin(phase * x));
      right->at(x, y) = to_gray(128.0 + 100.0 * std::sin(phase * (static_cast<double>(x) + disparity_px)));
    }
  }
  return true;
}

}  // namespace hybridloc::test
