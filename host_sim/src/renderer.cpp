// The Renderer's image pass (renderer.h): visibility by z-buffer over every surface, then one
// shading pass (trilinear texture sample, light, gray noise) per covered pixel.
//
// A pixel (x, y) looks along d = ((x - cx) / f, (y - cy) / f, 1) in camera coordinates. A surface
// p0 + s e1 + t e2 (camera coordinates) meets that ray at s = d.(e2 x p0) / d.n, t = d.(p0 x e1) / d.n,
// z = p0.n / d.n with n = e1 x e2: three ratios of functions linear in (x, y). A pixel shows the
// surface when 0 <= s, t <= 1 (s + t <= 1 for a triangle) and z is the nearest; no edge
// functions and no triangle setup are needed, and the screen box of the surface (clipped at the
// near plane) bounds the pixels tested.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/renderer.h"

namespace hybridloc::sim {
namespace {

constexpr double kNearMm = 10.0;           // nearest depth drawn
constexpr float kBackgroundGray = 100.0f;  // where no surface is (outside a world without walls)

// a . (x, y, 1): a linear function of the pixel.
struct Linear {
  double a = 0, b = 0, c = 0;
  double at(double x, double y) const { return a * x + b * y + c; }
};

// d . v as a function of the pixel, for intrinsics f, cx, cy.
Linear along_ray(const double v[3], double f, double cx, double cy) {
  return Linear{v[0] / f, v[1] / f, v[2] - cx * v[0] / f - cy * v[1] / f};
}

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

double dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Approximately standard normal from one 64-bit draw: the sum of four 16-bit uniforms, centred
// and scaled to unit variance (bounded at +-3.46).
float normal_from(std::uint64_t r) {
  const std::uint32_t sum =
      static_cast<std::uint32_t>(r & 0xFFFF) + static_cast<std::uint32_t>((r >> 16) & 0xFFFF) +
      static_cast<std::uint32_t>((r >> 32) & 0xFFFF) + static_cast<std::uint32_t>(r >> 48);
  return (static_cast<float>(sum) * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

}  // namespace

CameraPose camera_pose(const CameraSpec& camera, const algo::Pose2& robot_in_world, int direction, Eye eye) {
  const int directions = std::max(1, camera.directions);
  const double phi = robot_in_world.theta_rad + 2.0 * algo::kPi * direction / directions;
  const double c = std::cos(phi), s = std::sin(phi);
  CameraPose p;
  p.forward[0] = c;
  p.forward[1] = s;
  p.forward[2] = 0.0;
  p.right[0] = s;
  p.right[1] = -c;
  p.right[2] = 0.0;
  p.down[0] = 0.0;
  p.down[1] = 0.0;
  p.down[2] = -1.0;
  const double b = eye == Eye::kRight ? camera.baseline_mm : 0.0;
  p.origin_mm[0] = robot_in_world.x_mm + b * p.right[0];
  p.origin_mm[1] = robot_in_world.y_mm + b * p.right[1];
  p.origin_mm[2] = camera.height_mm;
  return p;
}

void Renderer::render_eye(const algo::Pose2& robot_in_world, int direction, Eye eye,
                          const RenderOptions& options, RenderedView* out) const {
  RenderOptions o = options;
  // Independent noise per eye and direction from one seed.
  o.seed = options.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(direction) * 2 +
           (eye == Eye::kRight ? 1 : 0);
  render(camera_pose(world_.camera, robot_in_world, direction, eye), o, out);
}

void Renderer::render(const CameraPose& pose, const RenderOptions& options, RenderedView* out) const {
  const CameraSpec& cam = world_.camera;
  const int width = std::max(1, cam.image_width_px), height = std::max(1, cam.image_height_px);
  const double f = cam.focal_px, cx = cam.cx_px, cy = cam.cy_px;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  out->width_px = width;
  out->height_px = height;
  out->gray.assign(n, 0);
  out->object.assign(n, -1);
  out->depth_mm.assign(n, 0.0f);  // inverse depth during the visibility pass
  out->surface.assign(n, -1);
  float* zbuf = out->depth_mm.data();
  std::int32_t* ids = out->surface.data();

  // Per surface: the linear functions of the pixel, kept for the shading pass.
  struct Setup {
    Linear den, s, t;
    double z_num;
  };
  std::vector<Setup> setups(surfaces_.size());
  const double* o = pose.origin_mm;
  auto to_cam = [&](const double w[3], double c[3]) {
    c[0] = dot(pose.right, w);
    c[1] = dot(pose.down, w);
    c[2] = dot(pose.forward, w);
  };

  for (std::size_t i = 0; i < surfaces_.size(); ++i) {
    const Surface& sf = surfaces_[i];
    const double rel[3] = {sf.p0[0] - o[0], sf.p0[1] - o[1], sf.p0[2] - o[2]};
    if (dot(sf.normal, rel) >= 0.0) continue;  // seen from behind (or edge-on)
    double p[3], e1[3], e2[3];
    to_cam(rel, p);
    to_cam(sf.e1, e1);
    to_cam(sf.e2, e2);
    // Corners, clipped at the near plane, give the screen box.
    double corners[4][3];
    int nc = sf.triangle ? 3 : 4;
    for (int k = 0; k < 3; ++k) {
      corners[0][k] = p[k];
      corners[1][k] = p[k] + e1[k];
      corners[2][k] = sf.triangle ? p[k] + e2[k] : p[k] + e1[k] + e2[k];
      corners[3][k] = p[k] + e2[k];
    }
    double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, y_min = x_min, y_max = -x_min;
    auto extend = [&](const double c[3]) {
      const double x = f * c[0] / c[2] + cx, y = f * c[1] / c[2] + cy;
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
      y_min = std::min(y_min, y);
      y_max = std::max(y_max, y);
    };
    for (int k = 0; k < nc; ++k) {
      const double* a = corners[k];
      const double* b = corners[(k + 1) % nc];
      if (a[2] >= kNearMm) extend(a);
      if ((a[2] >= kNearMm) != (b[2] >= kNearMm)) {  // the edge crosses the near plane
        const double u = (kNearMm - a[2]) / (b[2] - a[2]);
        const double c[3] = {a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), kNearMm};
        extend(c);
      }
    }
    if (!(x_max >= x_min)) continue;  // wholly behind the near plane
    const int x0 = static_cast<int>(std::max(0.0, std::floor(x_min)));
    const int x1 = static_cast<int>(std::min(width - 1.0, std::ceil(x_max)));
    const int y0 = static_cast<int>(std::max(0.0, std::floor(y_min)));
    const int y1 = static_cast<int>(std::min(height - 1.0, std::ceil(y_max)));
    if (x0 > x1 || y0 > y1) continue;

    double nn[3], vs[3], vt[3];
    cross(e1, e2, nn);
    cross(e2, p, vs);
    cross(p, e1, vt);
    Setup& su = setups[i];
    su.den = along_ray(nn, f, cx, cy);
    su.s = along_ray(vs, f, cx, cy);
    su.t = along_ray(vt, f, cx, cy);
    su.z_num = dot(p, nn);
    if (su.z_num == 0.0) continue;  // the camera lies in the surface's plane
    // Inverse depth den / z_num is linear in the pixel: the z-buffer keeps it (larger is nearer).
    const double sigma = su.z_num > 0.0 ? 1.0 : -1.0;
    const double inv_z_num = 1.0 / su.z_num;
    const Linear w{su.den.a * inv_z_num, su.den.b * inv_z_num, su.den.c * inv_z_num};
    // Coverage as linear inequalities g(x, y) >= 0 (times sigma, so den > 0 on the visible side):
    // den > 0, s >= 0, s <= 1 (den - s >= 0), t >= 0, t <= 1 or s + t <= 1, z > near.
    Linear g[6];
    int ng = 0;
    auto add = [&](double a, double b, double c) { g[ng++] = Linear{sigma * a, sigma * b, sigma * c}; };
    const Linear& d = su.den;
    add(d.a, d.b, d.c);
    add(su.s.a, su.s.b, su.s.c);
    add(su.t.a, su.t.b, su.t.c);
    if (sf.triangle) {
      add(d.a - su.s.a - su.t.a, d.b - su.s.b - su.t.b, d.c - su.s.c - su.t.c);
    } else {
      add(d.a - su.s.a, d.b - su.s.b, d.c - su.s.c);
      add(d.a - su.t.a, d.b - su.t.b, d.c - su.t.c);
    }
    add(-kNearMm * d.a, -kNearMm * d.b, su.z_num - kNearMm * d.c);
    const std::int32_t id = static_cast<std::int32_t>(i);
    for (int y = y0; y <= y1; ++y) {
      // The row's covered span: the intersection of the half-lines g_k(x, y) >= 0.
      double lo = x0, hi = x1;
      for (int k = 0; k < ng && lo <= hi; ++k) {
        const double a = g[k].a, b = g[k].b * y + g[k].c;
        if (a > 0.0) {
          lo = std::max(lo, -b / a);
        } else if (a < 0.0) {
          hi = std::min(hi, -b / a);
        } else if (b < 0.0) {
          hi = lo - 1.0;
        }
      }
      if (!(lo <= hi)) continue;
      const int xa = static_cast<int>(std::ceil(lo - 1e-9)), xb = static_cast<int>(std::floor(hi + 1e-9));
      float* zrow = zbuf + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
      std::int32_t* idrow = ids + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
      double wx = w.at(xa, y);
      for (int x = xa; x <= xb; ++x, wx += w.a) {
        const float wf = static_cast<float>(wx);
        if (wf > zrow[x]) {
          zrow[x] = wf;
          idrow[x] = id;
        }
      }
    }
  }

  // Shading: texture coordinates and their pixel derivatives give the footprint (mip level).
  algo::Rng rng(options.seed);
  const bool noisy = options.noise && cam.gray_noise_sigma > 0.0;
  const float sigma = static_cast<float>(cam.gray_noise_sigma);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t k =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      float value = kBackgroundGray;
      const std::int32_t id = ids[k];
      if (id >= 0) {
        const Surface& sf = surfaces_[static_cast<std::size_t>(id)];
        const Setup& su = setups[static_cast<std::size_t>(id)];
        const float inv = static_cast<float>(1.0 / su.den.at(x, y));
        const float s = static_cast<float>(su.s.at(x, y)) * inv, t = static_cast<float>(su.t.at(x, y)) * inv;
        const float u = sf.u0 + s * sf.u_s + t * sf.u_t;
        const float v = sf.v0 + s * sf.v_s + t * sf.v_t;
        float footprint = 0.0f;
        if (options.mipmap) {
          const float da = static_cast<float>(su.den.a), db = static_cast<float>(su.den.b);
          const float ds_dx = (static_cast<float>(su.s.a) - s * da) * inv;
          const float ds_dy = (static_cast<float>(su.s.b) - s * db) * inv;
          const float dt_dx = (static_cast<float>(su.t.a) - t * da) * inv;
          const float dt_dy = (static_cast<float>(su.t.b) - t * db) * inv;
          const float du_dx = ds_dx * sf.u_s + dt_dx * sf.u_t, dv_dx = ds_dx * sf.v_s + dt_dx * sf.v_t;
          const float du_dy = ds_dy * sf.u_s + dt_dy * sf.u_t, dv_dy = ds_dy * sf.v_s + dt_dy * sf.v_t;
          footprint = std::sqrt(std::max(du_dx * du_dx + dv_dx * dv_dx, du_dy * du_dy + dv_dy * dv_dy));
        }
        const float texel = texture_table_[static_cast<std::size_t>(sf.texture)]->sample(u, v, footprint);
        value = (sf.bias + sf.gain * texel) * sf.light;
        out->object[k] = sf.object;
        zbuf[k] = 1.0f / zbuf[k];
      }
      if (noisy) value += sigma * normal_from(rng.next_u64());
      out->gray[k] = static_cast<std::uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));
    }
  }
}

}  // namespace hybridloc::sim
