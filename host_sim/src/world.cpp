// Polygon queries of the world model (world frame, millimetres).
#include <algorithm>
#include <cmath>

#include "geometry2d.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Even-odd rule with the half-open crossing test: a point on an edge shared by
// two polygons of a tiling belongs to exactly one of them.
bool Polygon::contains(const Vec2& p) const {
  bool inside = false;
  const std::size_t n = vertices_mm.size();
  if (n < 3) return false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = vertices_mm[i];
    const Vec2& b = vertices_mm[j];
    if ((a.y_mm > p.y_mm) != (b.y_mm > p.y_mm)) {
      const double x_cross = a.x_mm + (p.y_mm - a.y_mm) * (b.x_mm - a.x_mm) / (b.y_mm - a.y_mm);
      if (p.x_mm < x_cross) inside = !inside;
    }
  }
  return inside;
}

namespace detail {

double signed_area_mm2(const Polygon& p) {
  double s = 0.0;
  const std::size_t n = p.vertices_mm.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    s += cross(p.vertices_mm[j].x_mm, p.vertices_mm[j].y_mm, p.vertices_mm[i].x_mm, p.vertices_mm[i].y_mm);
  }
  return 0.5 * s;
}

double distance_to_segment_mm(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double ex = b.x_mm - a.x_mm, ey = b.y_mm - a.y_mm;
  const double len2 = ex * ex + ey * ey;
  double t = 0.0;
  if (len2 > 0.0) t = std::clamp(((p.x_mm - a.x_mm) * ex + (p.y_mm - a.y_mm) * ey) / len2, 0.0, 1.0);
  return std::hypot(p.x_mm - (a.x_mm + t * ex), p.y_mm - (a.y_mm + t * ey));
}

double distance_to_boundary_mm(const Polygon& poly, const Vec2& p) {
  double best = INFINITY;
  const std::size_t n = poly.vertices_mm.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    best = std::min(best, distance_to_segment_mm(p, poly.vertices_mm[j], poly.vertices_mm[i]));
  }
  return best;
}

namespace {

// Length of the overlap of two segments lying on one line (0 if not collinear).
double collinear_overlap_mm(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const double ex = a1.x_mm - a0.x_mm, ey = a1.y_mm - a0.y_mm;
  const double len = std::hypot(ex, ey);
  if (len <= 0.0) return 0.0;
  const double ux = ex / len, uy = ey / len;
  constexpr double kOnLineMm = 0.5;
  const double d0 = cross(ux, uy, b0.x_mm - a0.x_mm, b0.y_mm - a0.y_mm);
  const double d1 = cross(ux, uy, b1.x_mm - a0.x_mm, b1.y_mm - a0.y_mm);
  if (std::fabs(d0) > kOnLineMm || std::fabs(d1) > kOnLineMm) return 0.0;
  const double s0 = ux * (b0.x_mm - a0.x_mm) + uy * (b0.y_mm - a0.y_mm);
  const double s1 = ux * (b1.x_mm - a0.x_mm) + uy * (b1.y_mm - a0.y_mm);
  const double lo = std::max(0.0, std::min(s0, s1));
  const double hi = std::min(len, std::max(s0, s1));
  return hi - lo;
}

bool segments_cross(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const double ex = a1.x_mm - a0.x_mm, ey = a1.y_mm - a0.y_mm;
  const double fx = b1.x_mm - b0.x_mm, fy = b1.y_mm - b0.y_mm;
  const double den = cross(ex, ey, fx, fy);
  if (std::fabs(den) < 1e-12) return false;
  const double gx = b0.x_mm - a0.x_mm, gy = b0.y_mm - a0.y_mm;
  const double t = cross(gx, gy, fx, fy) / den;
  const double s = cross(gx, gy, ex, ey) / den;
  constexpr double kInterior = 1e-9;  // touching at an end point is not crossing
  return t > kInterior && t < 1.0 - kInterior && s > kInterior && s < 1.0 - kInterior;
}

}  // namespace

bool polygons_touch(const Polygon& a, const Polygon& b, double min_shared_mm) {
  const std::size_t na = a.vertices_mm.size(), nb = b.vertices_mm.size();
  if (na < 3 || nb < 3) return false;
  double shared = 0.0;
  for (std::size_t i = 0, j = na - 1; i < na; j = i++) {
    for (std::size_t k = 0, l = nb - 1; k < nb; l = k++) {
      const Vec2 &a0 = a.vertices_mm[j], &a1 = a.vertices_mm[i];
      const Vec2 &b0 = b.vertices_mm[l], &b1 = b.vertices_mm[k];
      if (segments_cross(a0, a1, b0, b1)) return true;
      shared += std::max(0.0, collinear_overlap_mm(a0, a1, b0, b1));
    }
  }
  if (shared > min_shared_mm) return true;
  // One inside the other without crossing edges: test a vertex away from the boundary.
  for (const Vec2& v : a.vertices_mm) {
    if (b.contains(v) && distance_to_boundary_mm(b, v) > 0.5) return true;
  }
  for (const Vec2& v : b.vertices_mm) {
    if (a.contains(v) && distance_to_boundary_mm(a, v) > 0.5) return true;
  }
  return false;
}

}  // namespace detail
}  // namespace hybridloc::sim
