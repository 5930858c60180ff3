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
  return algo::distance_to_segment_mm(p, a, b);
}

double distance_to_boundary_mm(const Polygon& poly, const Vec2& p) {
  return algo::distance_to_boundary_mm(poly.vertices_mm.data(), poly.vertices_mm.size(), p);
}

}  // namespace detail
}  // namespace hybridloc::sim
