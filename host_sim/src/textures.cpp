// Mip-mapped textures, the loading of a world's object pictures, and the procedural patterns of
// the rendered camera (textures.h). Called by the Renderer, the experiments and the tests.
#include "hybridloc/sim/textures.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <utility>

#include "hybridloc/algo/rng.h"

#ifndef HYBRIDLOC_TEXTURES_DIR
#define HYBRIDLOC_TEXTURES_DIR "../shared/data/textures"
#endif

namespace hybridloc::sim {
namespace {

// Half-size level by a 2x2 box filter; an odd last row or column is averaged with itself.
Picture half(const Picture& p) {
  Picture h;
  h.width_px = std::max(1, (p.width_px + 1) / 2);
  h.height_px = std::max(1, (p.height_px + 1) / 2);
  h.gray.resize(static_cast<std::size_t>(h.width_px) * static_cast<std::size_t>(h.height_px));
  for (int y = 0; y < h.height_px; ++y) {
    const int y0 = std::min(2 * y, p.height_px - 1), y1 = std::min(2 * y + 1, p.height_px - 1);
    for (int x = 0; x < h.width_px; ++x) {
      const int x0 = std::min(2 * x, p.width_px - 1), x1 = std::min(2 * x + 1, p.width_px - 1);
      const int sum = p.at(x0, y0) + p.at(x1, y0) + p.at(x0, y1) + p.at(x1, y1);
      h.gray[static_cast<std::size_t>(y) * static_cast<std::size_t>(h.width_px) +
             static_cast<std::size_t>(x)] = static_cast<std::uint8_t>((sum + 2) / 4);
    }
  }
  return h;
}

int wrap_index(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// Pseudo-random value in [0, 1) of a lattice point (tiling with period `period` cells).
float lattice(std::uint32_t seed, int octave, int ix, int iy, int period) {
  std::uint64_t h =
      (static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(octave) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(wrap_index(ix, period)) * 0xBF58476D1CE4E5B9ull;
  h ^= static_cast<std::uint64_t>(wrap_index(iy, period)) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86659FD93ull;
  h ^= h >> 32;
  return static_cast<float>(h & 0xFFFFFF) / 16777216.0f;
}

float smooth(float t) {
  return t * t * (3.0f - 2.0f * t);
}

// Value noise in [0, 1) at pixel (x, y) with cells of cell_px pixels, tiling over size_px.
float value_noise(std::uint32_t seed, int octave, int x, int y, int cell_px, int size_px) {
  const int period = std::max(1, size_px / cell_px);
  const float fx = (static_cast<float>(x) + 0.5f) / static_cast<float>(cell_px);
  const float fy = (static_cast<float>(y) + 0.5f) / static_cast<float>(cell_px);
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  const float tx = smooth(fx - static_cast<float>(ix)), ty = smooth(fy - static_cast<float>(iy));
  const float a = lattice(seed, octave, ix, iy, period), b = lattice(seed, octave, ix + 1, iy, period);
  const float c = lattice(seed, octave, ix, iy + 1, period),
              d = lattice(seed, octave, ix + 1, iy + 1, period);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

std::uint8_t to_gray(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0l, 255l));
}

}  // namespace

MipTexture::MipTexture(Picture level0, bool repeat) : repeat_(repeat) {
  if (level0.empty()) return;
  levels_.push_back(std::move(level0));
  while (levels_.back().width_px > 1 || levels_.back().height_px > 1) levels_.push_back(half(levels_.back()));
  float scale = 1.0f;
  for (const Picture& p : levels_) {
    const bool pow2 = (p.width_px & (p.width_px - 1)) == 0 && (p.height_px & (p.height_px - 1)) == 0;
    views_.push_back(LevelView{p.gray.data(), p.width_px, p.height_px, scale, repeat && pow2});
    scale *= 0.5f;
  }
  max_lod_ = static_cast<float>(levels_.size() - 1);
}

void MipTexture::edge(int w, int h, int* x0, int* x1, int* y0, int* y1) const {
  if (repeat_) {
    *x0 = wrap_index(*x0, w);
    *x1 = wrap_index(*x1, w);
    *y0 = wrap_index(*y0, h);
    *y1 = wrap_index(*y1, h);
  } else {
    *x0 = std::clamp(*x0, 0, w - 1);
    *x1 = std::clamp(*x1, 0, w - 1);
    *y0 = std::clamp(*y0, 0, h - 1);
    *y1 = std::clamp(*y1, 0, h - 1);
  }
}

float MipTexture::sample_level(std::size_t level, float u, float v) const {
  if (levels_.empty()) return 0.0f;
  const LevelView& p = views_[std::min(level, views_.size() - 1)];
  return bilinear(p, u * p.scale - 0.5f, v * p.scale - 0.5f);
}

std::string default_textures_dir() {
  return HYBRIDLOC_TEXTURES_DIR;
}

std::string textures_dir_for(const World& world, const std::string& override_dir) {
  if (!override_dir.empty()) return override_dir;
  if (world.textures_dir.empty()) return default_textures_dir();
  const std::filesystem::path dir(world.textures_dir);
  if (dir.is_absolute() || world.source_name.empty()) return dir.string();
  return (std::filesystem::path(world.source_name).parent_path() / dir).string();
}

bool load_textures(const World& world, const std::string& override_dir, TextureSet* out, std::string* error) {
  std::string local;
  std::string& err = error != nullptr ? *error : local;
  if (out == nullptr) {
    err = "load_textures: no output given";
    return false;
  }
  TextureSet set;
  const std::filesystem::path dir(textures_dir_for(world, override_dir));
  std::map<std::string, int> by_path;
  for (const ObjectSpec& o : world.objects) {
    if (o.texture.empty()) {
      set.object_picture.push_back(-1);
      continue;
    }
    const std::filesystem::path name(o.texture);
    const std::string path = name.is_absolute() ? name.string() : (dir / name).string();
    const auto found = by_path.find(path);
    if (found != by_path.end()) {
      set.object_picture.push_back(found->second);
      continue;
    }
    Picture picture;
    std::string why;
    if (!read_picture(path, &picture, &why)) {
      const std::string where = world.source_name.empty() || o.source_line <= 0
                                    ? "world '" + world.name + "'"
                                    : world.source_name + ":" + std::to_string(o.source_line);
      err = where + ": object " + o.label + ": texture '" + o.texture + "': " + why;
      return false;
    }
    const int index = static_cast<int>(set.pictures.size());
    set.pictures.emplace_back(std::move(picture), false);
    set.paths.push_back(path);
    by_path[path] = index;
    set.object_picture.push_back(index);
  }
  *out = std::move(set);
  return true;
}

Picture surface_noise_picture(std::uint32_t seed, int size_px) {
  Picture p;
  p.width_px = p.height_px = std::max(8, size_px);
  p.gray.resize(static_cast<std::size_t>(p.width_px) * static_cast<std::size_t>(p.height_px));
  // Octaves: cell size in pixels and amplitude in gray levels (mean 128).
  const struct {
    int cell_px;
    double amplitude;
  } octaves[] = {{64, 60.0}, {16, 40.0}, {4, 24.0}};
  for (int y = 0; y < p.height_px; ++y) {
    for (int x = 0; x < p.width_px; ++x) {
      double v = 128.0;
      for (int o = 0; o < 3; ++o) {
        v += octaves[o].amplitude * (value_noise(seed, o, x, y, octaves[o].cell_px, p.width_px) - 0.5);
      }
      p.gray[static_cast<std::size_t>(y) * static_cast<std::size_t>(p.width_px) +
             static_cast<std::size_t>(x)] = to_gray(v);
    }
  }
  return p;
}

Picture object_pattern_picture(std::uint32_t seed, int size_px) {
  Picture p;
  p.width_px = p.height_px = std::max(8, size_px);
  const double size = p.width_px;
  std::vector<double> v(static_cast<std::size_t>(p.width_px) * static_cast<std::size_t>(p.height_px));
  algo::Rng rng(0x5041545445524E00ull ^ seed);  // "PATTERN"
  const double background = rng.uniform(60.0, 190.0);
  for (double& x : v) x = background;
  // Discs of random gray levels and sizes: blob-like keypoints at several scales.
  for (int k = 0; k < 90; ++k) {
    const double cx = rng.uniform(0.0, size), cy = rng.uniform(0.0, size);
    const double r = size * rng.uniform(0.015, 0.08);
    const double g = rng.uniform(0.0, 255.0);
    const int x0 = std::max(0, static_cast<int>(cx - r)),
              x1 = std::min(p.width_px - 1, static_cast<int>(cx + r));
    const int y0 = std::max(0, static_cast<int>(cy - r)),
              y1 = std::min(p.height_px - 1, static_cast<int>(cy + r));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) <= r) {
          v[static_cast<std::size_t>(y) * static_cast<std::size_t>(p.width_px) +
            static_cast<std::size_t>(x)] = g;
        }
      }
    }
  }
  p.gray.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) p.gray[i] = to_gray(v[i]);
  return p;
}

}  // namespace hybridloc::sim
