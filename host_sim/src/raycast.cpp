// Ray casting against the floor plan: obstacle edges (prisms from the floor to
// their height) and people (vertical cylinders). World frame, millimetres.
#include <cmath>

#include "geometry2d.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

void Simulator::build_segments() {
  segments_.clear();
  for (const Obstacle& o : world_.obstacles) {
    const std::vector<Vec2>& v = o.shape.vertices_mm;
    const std::size_t n = v.size();
    if (n < 2) continue;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      segments_.push_back(Segment{v[j].x_mm, v[j].y_mm, v[i].x_mm, v[i].y_mm, o.height_mm});
    }
  }
}

double Simulator::cast_ray(double ox_mm, double oy_mm, double dx, double dy, double min_height_mm) const {
  double best = INFINITY;
  for (const Segment& s : segments_) {
    if (s.height_mm <= min_height_mm) continue;
    const double ex = s.bx_mm - s.ax_mm, ey = s.by_mm - s.ay_mm;
    const double den = detail::cross(dx, dy, ex, ey);
    if (std::fabs(den) < 1e-12) continue;  // parallel: a grazing ray hits the neighbouring edge
    const double gx = s.ax_mm - ox_mm, gy = s.ay_mm - oy_mm;
    const double t = detail::cross(gx, gy, ex, ey) / den;
    if (t <= 0.0 || t >= best) continue;
    const double u = detail::cross(gx, gy, dx, dy) / den;
    if (u < 0.0 || u > 1.0) continue;
    best = t;
  }
  for (const PersonSpec& p : world_.people) {
    if (p.height_mm <= min_height_mm) continue;
    const double cx = ox_mm - p.x_mm, cy = oy_mm - p.y_mm;
    const double b = dx * cx + dy * cy;
    const double c = cx * cx + cy * cy - p.radius_mm * p.radius_mm;
    const double disc = b * b - c;
    if (disc < 0.0) continue;
    const double root = std::sqrt(disc);
    double t = -b - root;
    if (t <= 0.0) t = -b + root;  // ray starts inside the person
    if (t > 0.0 && t < best) best = t;
  }
  return best;
}

bool Simulator::in_sight(const Vec2& a, const Vec2& b, double height_mm) const {
  const double len = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
  if (len <= 0.0) return true;
  return cast_ray(a.x_mm, a.y_mm, (b.x_mm - a.x_mm) / len, (b.y_mm - a.y_mm) / len, height_mm) >= len;
}

bool Simulator::occluded(const double a_mm[3], const double b_mm[3], double end_margin_mm) const {
  const double dx = b_mm[0] - a_mm[0], dy = b_mm[1] - a_mm[1], dz = b_mm[2] - a_mm[2];
  const double len = std::hypot(dx, dy);
  if (len <= end_margin_mm) return false;
  const double t_max = 1.0 - end_margin_mm / len;
  const double min_x = std::fmin(a_mm[0], b_mm[0]), max_x = std::fmax(a_mm[0], b_mm[0]);
  const double min_y = std::fmin(a_mm[1], b_mm[1]), max_y = std::fmax(a_mm[1], b_mm[1]);
  for (const Segment& s : segments_) {
    if (std::fmax(s.ax_mm, s.bx_mm) < min_x || std::fmin(s.ax_mm, s.bx_mm) > max_x ||
        std::fmax(s.ay_mm, s.by_mm) < min_y || std::fmin(s.ay_mm, s.by_mm) > max_y) {
      continue;
    }
    const double ex = s.bx_mm - s.ax_mm, ey = s.by_mm - s.ay_mm;
    const double den = detail::cross(dx, dy, ex, ey);
    if (std::fabs(den) < 1e-12) continue;
    const double gx = s.ax_mm - a_mm[0], gy = s.ay_mm - a_mm[1];
    const double t = detail::cross(gx, gy, ex, ey) / den;
    if (t <= 0.0 || t >= t_max) continue;
    const double u = detail::cross(gx, gy, dx, dy) / den;
    if (u < 0.0 || u > 1.0) continue;
    // The line's height is linear along it, so inside a prism it is lowest where
    // it enters or leaves: testing every edge crossing is exact.
    if (a_mm[2] + t * dz < s.height_mm) return true;
  }
  for (const PersonSpec& p : world_.people) {
    // Segment a + t (b - a), t in [0, t_max], against the circle.
    const double cx = a_mm[0] - p.x_mm, cy = a_mm[1] - p.y_mm;
    const double qa = dx * dx + dy * dy;
    const double qb = 2.0 * (dx * cx + dy * cy);
    const double qc = cx * cx + cy * cy - p.radius_mm * p.radius_mm;
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) continue;
    const double root = std::sqrt(disc);
    const double t0 = std::fmax((-qb - root) / (2.0 * qa), 0.0);
    const double t1 = std::fmin((-qb + root) / (2.0 * qa), t_max);
    if (t0 > t1) continue;
    const double z_min = std::fmin(a_mm[2] + t0 * dz, a_mm[2] + t1 * dz);
    if (z_min < p.height_mm) return true;
  }
  return false;
}

}  // namespace hybridloc::sim
