// Polygon queries of the world model (world frame, millimetres).
#include <algorithm>
#include <cmath>

#include "geometry2d.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Even-odd rule with the half-open crossing test: a point on an edge shared by
// two polygons of a tiling belongs to exactly one of them.
bool Polygon::contains(const Vec2& p) const {
  return algo::polygon_contains(vertices_mm.data(), vertices_mm.size(), p);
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

}  // namespace detail
}  // namespace hybridloc::sim
