// drawn_regions_touch (drawn_regions.h): the regions' edges pairwise, crossing or lying on one line,
// then a vertex of one well inside the other.
#include "drawn_regions.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping::detail {
namespace {

// A region's vertex in double precision (the drawn regions come as floats).
struct Vertex {
  double x_mm = 0.0;
  double y_mm = 0.0;
};

using Region = std::vector<Vertex>;

Region to_region(const std::vector<algo::Point2>& points) {
  Region r;
  r.reserve(points.size());
  for (const algo::Point2& p : points) r.push_back(Vertex{p.x_mm, p.y_mm});
  return r;
}

double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

// Even-odd rule with the half-open crossing test.
bool contains(const Region& r, const Vertex& p) {
  return algo::polygon_contains(r.data(), r.size(), p);
}

double distance_to_boundary_mm(const Region& r, const Vertex& p) {
  return algo::distance_to_boundary_mm(r.data(), r.size(), p);
}

// Length of the overlap of two segments lying on one line (0 if not collinear).
double collinear_overlap_mm(const Vertex& a0, const Vertex& a1, const Vertex& b0, const Vertex& b1) {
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

bool segments_cross(const Vertex& a0, const Vertex& a1, const Vertex& b0, const Vertex& b1) {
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

bool drawn_regions_touch(const std::vector<algo::Point2>& drawn_a, const std::vector<algo::Point2>& drawn_b,
                         double min_shared_mm) {
  if (drawn_a.size() < 3 || drawn_b.size() < 3) return false;
  const Region a = to_region(drawn_a), b = to_region(drawn_b);
  const std::size_t na = a.size(), nb = b.size();
  double shared = 0.0;
  for (std::size_t i = 0, j = na - 1; i < na; j = i++) {
    for (std::size_t k = 0, l = nb - 1; k < nb; l = k++) {
      if (segments_cross(a[j], a[i], b[l], b[k])) return true;
      shared += std::max(0.0, collinear_overlap_mm(a[j], a[i], b[l], b[k]));
    }
  }
  if (shared > min_shared_mm) return true;
  // One inside the other without crossing edges: test a vertex away from the boundary.
  for (const Vertex& v : a) {
    if (contains(b, v) && distance_to_boundary_mm(b, v) > 0.5) return true;
  }
  for (const Vertex& v : b) {
    if (contains(a, v) && distance_to_boundary_mm(a, v) > 0.5) return true;
  }
  return false;
}

}  // namespace hybridloc::mapping::detail
