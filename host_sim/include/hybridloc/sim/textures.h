// Textures of the rendered camera: mip-mapped 8-bit gray pictures sampled trilinearly, the
// pictures named by a world's objects (read from the textures directory), and the procedural
// textures of surfaces without a picture. Used by the Renderer (renderer.h); the experiments
// and tests load a world's pictures once with load_textures(). Host code.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/sim/picture_file.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// A picture and its mip levels (each half the size of the one before, 2x2 box filter, down to
// one pixel). Texel i of a level covers [i, i + 1); coordinates are given in level-0 texels.
class MipTexture {
 public:
  MipTexture() = default;
  // `repeat`: coordinates wrap around (tiling surface patterns); otherwise they clamp to the edge.
  MipTexture(Picture level0, bool repeat);
  // Movable, not copyable: the level views point into the levels' pixel buffers.
  MipTexture(MipTexture&&) noexcept = default;
  MipTexture& operator=(MipTexture&&) noexcept = default;
  MipTexture(const MipTexture&) = delete;
  MipTexture& operator=(const MipTexture&) = delete;

  int width_px() const { return levels_.empty() ? 0 : levels_[0].width_px; }
  int height_px() const { return levels_.empty() ? 0 : levels_[0].height_px; }
  std::size_t level_count() const { return levels_.size(); }
  const Picture& level(std::size_t i) const { return levels_[i]; }
  bool repeat() const { return repeat_; }

  // Gray value (0-255) at level-0 texel coordinates (u, v) for a pixel whose footprint is
  // `footprint_texels` level-0 texels across: bilinear within the two nearest levels, blended
  // (trilinear). A footprint of 1 or less samples level 0 bilinearly.
  float sample(float u, float v, float footprint_texels) const {
    if (levels_.empty()) return 0.0f;
    if (!(footprint_texels > 1.0f)) return bilinear(views_[0], u - 0.5f, v - 0.5f);
    const float lod = std::min(fast_log2(footprint_texels), max_lod_);
    const int l0 = static_cast<int>(lod);
    const float t = lod - static_cast<float>(l0);
    const LevelView& a = views_[static_cast<std::size_t>(l0)];
    const float va = bilinear(a, u * a.scale - 0.5f, v * a.scale - 0.5f);
    if (t <= 0.0f) return va;
    const LevelView& b = views_[static_cast<std::size_t>(l0) + 1];
    return va + (bilinear(b, u * b.scale - 0.5f, v * b.scale - 0.5f) - va) * t;
  }
  // Bilinear sample of one level (for tests and the minification measurement).
  float sample_level(std::size_t level, float u, float v) const;

  // log2(x) for x > 0 from the float's exponent and a quadratic in its mantissa (error < 0.01),
  // enough to pick mip levels.
  static float fast_log2(float x) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 0xFF) - 128);
    bits = (bits & 0x007FFFFFu) | 0x3F800000u;  // mantissa in [1, 2)
    float m = 0.0f;
    std::memcpy(&m, &bits, sizeof m);
    return exponent + (-0.34484843f * m + 2.02466578f) * m - 0.67487759f;
  }

 private:
  struct LevelView {
    const std::uint8_t* data;
    int width_px, height_px;
    float scale;  // level texels per level-0 texel
    bool pow2_repeat;
  };
  // Bilinear at level texel coordinates (x, y) (texel centres at integers): wraps or clamps at
  // the edges.
  float bilinear(const LevelView& p, float x, float y) const {
    x = std::clamp(x, -1.0e9f, 1.0e9f);
    y = std::clamp(y, -1.0e9f, 1.0e9f);
    int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    x0 -= x < static_cast<float>(x0) ? 1 : 0;  // floor
    y0 -= y < static_cast<float>(y0) ? 1 : 0;
    const float tx = x - static_cast<float>(x0), ty = y - static_cast<float>(y0);
    int x1 = x0 + 1, y1 = y0 + 1;
    const int w = p.width_px, h = p.height_px;
    if (p.pow2_repeat) {  // tiling power-of-two sizes wrap by masking
      x0 &= w - 1;
      x1 &= w - 1;
      y0 &= h - 1;
      y1 &= h - 1;
    } else if (static_cast<unsigned>(x0) >= static_cast<unsigned>(w - 1) ||
               static_cast<unsigned>(y0) >= static_cast<unsigned>(h - 1)) {
      edge(w, h, &x0, &x1, &y0, &y1);
    }
    const std::uint8_t* r0 = p.data + static_cast<std::size_t>(y0) * static_cast<std::size_t>(w);
    const std::uint8_t* r1 = p.data + static_cast<std::size_t>(y1) * static_cast<std::size_t>(w);
    const float a = r0[x0], b = r0[x1], c = r1[x0], d = r1[x1];
    const float top = a + (b - a) * tx, bottom = c + (d - c) * tx;
    return top + (bottom - top) * ty;
  }
  void edge(int w, int h, int* x0, int* x1, int* y0, int* y1) const;  // wrap or clamp

  std::vector<Picture> levels_;
  std::vector<LevelView> views_;
  float max_lod_ = 0.0f;
  bool repeat_ = false;
};

// The pictures of a world's objects.
struct TextureSet {
  std::vector<MipTexture> pictures;
  std::vector<std::string> paths;   // the file each picture was read from
  std::vector<int> object_picture;  // per World::objects entry: index into pictures, -1 none
};

// The textures directory compiled into the host programs: ../shared/data/textures beside the
// repository (the CMake cache variable HYBRIDLOC_TEXTURES_DIR).
std::string default_textures_dir();
// The directory object textures are looked up in: override_dir when not empty, else the world's
// `textures` record (relative to the world file's directory), else default_textures_dir().
std::string textures_dir_for(const World& world, const std::string& override_dir);

// Reads every object's picture (a file shared by several objects is read once). On failure
// returns false with *error naming the world file and the object's line, e.g.
// "home.world:31: object C: texture 'fruits.jpg': /dir/fruits.jpg: cannot open file".
bool load_textures(const World& world, const std::string& override_dir, TextureSet* out, std::string* error);

// Deterministic procedural textures: a tiling gray noise pattern (several octaves of value noise,
// mean about 128) of size x size pixels for walls, furniture and floors, and a higher-contrast
// blob pattern for objects without a picture.
Picture surface_noise_picture(std::uint32_t seed, int size_px);
Picture object_pattern_picture(std::uint32_t seed, int size_px);

}  // namespace hybridloc::sim
