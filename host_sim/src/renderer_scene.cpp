// The Renderer's scene (renderer.h): the world's floor, ceiling, obstacles, objects and people
// turned into textured surfaces once, at construction.
#include <algorithm>
#include <cmath>

#include "geometry2d.h"
#include "hybridloc/sim/renderer.h"

namespace hybridloc::sim {
namespace {

constexpr double kSurfaceTexelMm = 10.0;    // texel size of the procedural surface noise
constexpr int kSurfaceNoisePx = 1024;       // its tile: 10.24 m before it repeats
constexpr int kObjectPatternPx = 256;       // pattern of an object without a picture
constexpr double kCeilingMarginMm = 100.0;  // ceiling at least this far above the camera
constexpr int kPersonSides = 8;

// Light from above and to one side: gray *= kAmbient + kDiffuse * max(0, n . light).
constexpr double kLight[3] = {0.35, 0.55, 0.7583};  // unit length
constexpr double kAmbient = 0.75;
constexpr double kDiffuse = 0.25;

// Mild surface noise: gray = base + kSurfaceGain * (noise - 128).
constexpr float kSurfaceGain = 0.35f;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull);
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 32);
}

// Texel offset of a surface in the noise tile, from a seed: surfaces do not line up.
float offset(std::uint64_t seed, int k) {
  return static_cast<float>(mix(seed, static_cast<std::uint64_t>(k)) % kSurfaceNoisePx);
}

// Ear clipping of a simple counter-clockwise polygon into triangles (index triples). Degenerate
// or self-intersecting rest: fanned.
std::vector<int> triangulate(const std::vector<Vec2>& v) {
  std::vector<int> out;
  std::vector<int> idx(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) idx[i] = static_cast<int>(i);
  auto cross3 = [&](int a, int b, int c) {
    return detail::cross(v[b].x_mm - v[a].x_mm, v[b].y_mm - v[a].y_mm, v[c].x_mm - v[a].x_mm,
                         v[c].y_mm - v[a].y_mm);
  };
  std::size_t guard = 0;
  while (idx.size() > 3 && guard++ < 4 * v.size() * v.size()) {
    const std::size_t n = idx.size();
    bool clipped = false;
    for (std::size_t i = 0; i < n && !clipped; ++i) {
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      if (cross3(a, b, c) <= 0.0) continue;  // reflex or flat
      bool empty = true;
      for (std::size_t k = 0; k < n && empty; ++k) {
        const int p = idx[k];
        if (p == a || p == b || p == c) continue;
        empty = !(cross3(a, b, p) >= 0.0 && cross3(b, c, p) >= 0.0 && cross3(c, a, p) >= 0.0);
      }
      if (!empty) continue;
      out.insert(out.end(), {a, b, c});
      idx.erase(idx.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) break;
  }
  for (std::size_t i = 1; i + 1 < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i], idx[i + 1]});
  return out;
}

void normalize(double v[3]) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n > 0.0) {
    for (int i = 0; i < 3; ++i) v[i] /= n;
  }
}

}  // namespace

Renderer::Renderer(const World& world, const TextureSet& textures) : world_(world) {
  surface_noise_ = MipTexture(surface_noise_picture(world.clutter_seed, kSurfaceNoisePx), true);
  // Patterns for objects without a picture, one per appearance seed (look-alikes share it).
  std::vector<int> pattern_of(world.objects.size(), -1);
  std::vector<std::uint32_t> pattern_seeds;
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    const bool has_picture = i < textures.object_picture.size() && textures.object_picture[i] >= 0;
    if (has_picture) continue;
    const std::uint32_t seed = world.objects[i].appearance_seed;
    const auto it = std::find(pattern_seeds.begin(), pattern_seeds.end(), seed);
    pattern_of[i] = static_cast<int>(it - pattern_seeds.begin());
    if (it == pattern_seeds.end()) pattern_seeds.push_back(seed);
  }
  for (std::uint32_t seed : pattern_seeds) {
    object_patterns_.emplace_back(object_pattern_picture(seed, kObjectPatternPx), false);
  }
  texture_table_.push_back(&surface_noise_);
  for (const MipTexture& t : textures.pictures) texture_table_.push_back(&t);
  const int first_pattern = static_cast<int>(texture_table_.size());
  for (const MipTexture& t : object_patterns_) texture_table_.push_back(&t);

  // Floor and ceiling over the world's bounds; the ceiling rests on the tallest obstacle, above
  // every object, person and the camera. A world without obstacles has no ceiling.
  double ceiling_mm = world.camera.height_mm + kCeilingMarginMm;
  for (const Obstacle& o : world.obstacles) ceiling_mm = std::max(ceiling_mm, o.height_mm);
  for (const ObjectSpec& o : world.objects)
    ceiling_mm = std::max(ceiling_mm, o.base_z_mm + o.height_mm + 1.0);
  for (const PersonSpec& p : world.people) ceiling_mm = std::max(ceiling_mm, p.height_mm + 1.0);
  const float wu = static_cast<float>(world.width_mm / kSurfaceTexelMm);
  const float hv = static_cast<float>(world.height_mm / kSurfaceTexelMm);
  const Frame origin{{0, 0, 0}, 1.0, 0.0};
  {
    // Seen from above: e1 to the right (+x), e2 "down" the view (-y).
    const double p0[3] = {0, world.height_mm, 0}, e1[3] = {world.width_mm, 0, 0},
                 e2[3] = {0, -world.height_mm, 0};
    const float uv[6] = {offset(1, 0), wu, 0, offset(1, 1), 0, hv};
    add_face(origin, p0, e1, e2, 0, uv, kSurfaceGain, 115.0f - kSurfaceGain * 128.0f, -1);
  }
  if (!world.obstacles.empty()) {
    const double p0[3] = {0, 0, ceiling_mm}, e1[3] = {world.width_mm, 0, 0}, e2[3] = {0, world.height_mm, 0};
    const float uv[6] = {offset(2, 0), wu, 0, offset(2, 1), 0, hv};
    add_face(origin, p0, e1, e2, 0, uv, 0.5f * kSurfaceGain, 205.0f - 0.5f * kSurfaceGain * 128.0f, -1);
  }
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    // Walls light, furniture by a gray of its own.
    const float base = o.height_mm >= ceiling_mm - 1.0
                           ? 170.0f
                           : static_cast<float>(70 + mix(world.clutter_seed, i + 100) % 110);
    add_obstacle(o, static_cast<std::uint32_t>(mix(world.clutter_seed, i)), base, -1);
  }
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    const ObjectSpec& o = world.objects[i];
    if (!o.present) continue;
    const int picture = i < textures.object_picture.size() ? textures.object_picture[i] : -1;
    const int texture = picture >= 0 ? 1 + picture : first_pattern + pattern_of[i];
    add_object(o, static_cast<std::int16_t>(i), texture);
  }
  for (std::size_t i = 0; i < world.people.size(); ++i) {
    add_person(world.people[i], static_cast<std::uint32_t>(mix(world.clutter_seed, 5000 + i)));
  }
}

void Renderer::add_surface(Surface s) {
  normalize(s.normal);
  const double n_dot_l = s.normal[0] * kLight[0] + s.normal[1] * kLight[1] + s.normal[2] * kLight[2];
  s.light = static_cast<float>(kAmbient + kDiffuse * std::max(0.0, n_dot_l));
  surfaces_.push_back(s);
}

void Renderer::add_face(const Frame& f, const double p0[3], const double e1[3], const double e2[3],
                        int texture, const float uv[6], float gain, float bias, std::int16_t object) {
  Surface s{};
  auto to_world_dir = [&](const double in[3], double out[3]) {
    out[0] = f.c * in[0] - f.s * in[1];
    out[1] = f.s * in[0] + f.c * in[1];
    out[2] = in[2];
  };
  to_world_dir(p0, s.p0);
  for (int k = 0; k < 3; ++k) s.p0[k] += f.origin[k];
  to_world_dir(e1, s.e1);
  to_world_dir(e2, s.e2);
  // Outward: e1 x e2 points away from the side it is seen from (e1 right, e2 down as seen).
  s.normal[0] = -(s.e1[1] * s.e2[2] - s.e1[2] * s.e2[1]);
  s.normal[1] = -(s.e1[2] * s.e2[0] - s.e1[0] * s.e2[2]);
  s.normal[2] = -(s.e1[0] * s.e2[1] - s.e1[1] * s.e2[0]);
  s.triangle = false;
  s.texture = texture;
  s.u0 = uv[0];
  s.u_s = uv[1];
  s.u_t = uv[2];
  s.v0 = uv[3];
  s.v_s = uv[4];
  s.v_t = uv[5];
  s.gain = gain;
  s.bias = bias;
  s.object = object;
  add_surface(s);
}

void Renderer::add_obstacle(const Obstacle& o, std::uint32_t seed, float base_gray, std::int16_t object) {
  std::vector<Vec2> v = o.shape.vertices_mm;
  if (v.size() < 3) return;
  if (detail::signed_area_mm2(o.shape) < 0.0) std::reverse(v.begin(), v.end());
  const Frame origin{{0, 0, 0}, 1.0, 0.0};
  const float bias = base_gray - kSurfaceGain * 128.0f;
  const float h_texels = static_cast<float>(o.height_mm / kSurfaceTexelMm);
  float along = offset(seed, 0);
  const float v_top = offset(seed, 1);
  const std::size_t n = v.size();
  for (std::size_t j = 0; j < n; ++j) {
    const Vec2& a = v[j];
    const Vec2& b = v[(j + 1) % n];
    const double len = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
    if (!(len > 0.0)) continue;
    // Counter-clockwise outline: seen from outside, a is on the left, b on the right.
    const double p0[3] = {a.x_mm, a.y_mm, o.height_mm};
    const double e1[3] = {b.x_mm - a.x_mm, b.y_mm - a.y_mm, 0.0};
    const double e2[3] = {0.0, 0.0, -o.height_mm};
    const float len_texels = static_cast<float>(len / kSurfaceTexelMm);
    const float uv[6] = {along, len_texels, 0, v_top, 0, h_texels};
    add_face(origin, p0, e1, e2, 0, uv, kSurfaceGain, bias, object);
    along += len_texels;
  }
  // The top, unless it is hidden in the ceiling.
  const std::vector<int> tri = triangulate(v);
  const float u_off = offset(seed, 2), v_off = offset(seed, 3);
  for (std::size_t k = 0; k + 2 < tri.size(); k += 3) {
    const Vec2& a = v[static_cast<std::size_t>(tri[k])];
    const Vec2& b = v[static_cast<std::size_t>(tri[k + 1])];
    const Vec2& c = v[static_cast<std::size_t>(tri[k + 2])];
    Surface s{};
    s.p0[0] = a.x_mm;
    s.p0[1] = a.y_mm;
    s.p0[2] = o.height_mm;
    s.e1[0] = b.x_mm - a.x_mm;
    s.e1[1] = b.y_mm - a.y_mm;
    s.e2[0] = c.x_mm - a.x_mm;
    s.e2[1] = c.y_mm - a.y_mm;
    s.normal[2] = 1.0;
    s.triangle = true;
    s.texture = 0;
    const float k_t = static_cast<float>(1.0 / kSurfaceTexelMm);
    s.u0 = u_off + static_cast<float>(a.x_mm) * k_t;
    s.u_s = static_cast<float>(s.e1[0]) * k_t;
    s.u_t = static_cast<float>(s.e2[0]) * k_t;
    s.v0 = v_off + static_cast<float>(a.y_mm) * k_t;
    s.v_s = static_cast<float>(s.e1[1]) * k_t;
    s.v_t = static_cast<float>(s.e2[1]) * k_t;
    s.gain = kSurfaceGain;
    s.bias = bias + 10.0f;  // tops a little lighter than the sides
    s.object = object;
    add_surface(s);
  }
}

void Renderer::add_person(const PersonSpec& p, std::uint32_t seed) {
  Obstacle o;
  o.height_mm = p.height_mm;
  for (int k = 0; k < kPersonSides; ++k) {
    const double a = 2.0 * algo::kPi * (k + 0.5) / kPersonSides;
    o.shape.vertices_mm.push_back(
        Vec2{p.x_mm + p.radius_mm * std::cos(a), p.y_mm + p.radius_mm * std::sin(a)});
  }
  add_obstacle(o, seed, 80.0f, -1);
}

void Renderer::add_object(const ObjectSpec& o, std::int16_t index, int texture) {
  const Frame f{{o.x_mm, o.y_mm, o.base_z_mm}, std::cos(o.yaw_rad), std::sin(o.yaw_rad)};
  const double w = o.width_mm, d = o.depth_mm, h = o.height_mm;
  const MipTexture& tex = *texture_table_[static_cast<std::size_t>(texture)];
  const float pw = static_cast<float>(tex.width_px()), ph = static_cast<float>(tex.height_px());
  // The four sides seen from outside (top-left corner, rightward edge), in wrap order
  // front (+x), left (+y), back (-x), right (-y); each continues where the one before ends.
  const double corners[4][3] = {
      {d / 2, -w / 2, h}, {d / 2, w / 2, h}, {-d / 2, w / 2, h}, {-d / 2, -w / 2, h}};
  const double edges[4][3] = {{0, w, 0}, {-d, 0, 0}, {0, -w, 0}, {d, 0, 0}};
  const double widths[4] = {w, d, w, d};
  const double down[3] = {0, 0, -h};
  const float plain_bias = 55.0f - kSurfaceGain * 128.0f;  // a panel's frame and back, a box's bottom
  const float none[6] = {0, 1, 0, 0, 0, 1};
  if (o.kind == ObjectKind::kBox) {
    // The picture wraps around the four sides like a label, and covers the top.
    const double perimeter = 2.0 * (w + d);
    double along = 0.0;
    for (int k = 0; k < 4; ++k) {
      const float u0 = static_cast<float>(along / perimeter) * pw;
      const float us = static_cast<float>(widths[k] / perimeter) * pw;
      const float uv[6] = {u0, us, 0, 0, 0, ph};
      add_face(f, corners[k], edges[k], down, texture, uv, 1.0f, 0.0f, index);
      along += widths[k];
    }
    // Top: the picture upright for a viewer in front (its top edge at the back).
    const double p0[3] = {-d / 2, -w / 2, h}, e1[3] = {0, w, 0}, e2[3] = {d, 0, 0};
    const float uv[6] = {0, pw, 0, 0, 0, ph};
    add_face(f, p0, e1, e2, texture, uv, 1.0f, 0.0f, index);
  } else {
    // Front: the picture cropped about its centre to the face's aspect ratio.
    float cw = pw, ch = ph;
    if (pw / ph > static_cast<float>(w / h)) {
      cw = ph * static_cast<float>(w / h);
    } else {
      ch = pw * static_cast<float>(h / w);
    }
    const float uv[6] = {0.5f * (pw - cw), cw, 0, 0.5f * (ph - ch), 0, ch};
    add_face(f, corners[0], edges[0], down, texture, uv, 1.0f, 0.0f, index);
    for (int k = 1; k < 4; ++k)
      add_face(f, corners[k], edges[k], down, 0, none, kSurfaceGain, plain_bias, index);
    const double p0[3] = {-d / 2, -w / 2, h}, e1[3] = {0, w, 0}, e2[3] = {d, 0, 0};
    add_face(f, p0, e1, e2, 0, none, kSurfaceGain, plain_bias, index);
  }
  // Bottom (seen from below when the object hangs above the camera).
  const double p0[3] = {d / 2, -w / 2, 0}, e1[3] = {0, w, 0}, e2[3] = {-d, 0, 0};
  add_face(f, p0, e1, e2, 0, none, kSurfaceGain, plain_bias, index);
}

}  // namespace hybridloc::sim
