// Points and poses. Frames: {R} robot (x forward, y left, z up), {N} node frame.
// Units are in the field names: millimetres and radians.
#pragma once

#include <cmath>
#include <cstddef>

#include "hybridloc/base/math.h"

namespace hybridloc::algo {

using ::hybridloc::kPi;  // base/math.h

constexpr double deg_to_rad(double deg) {
  return deg * kPi / 180.0;
}
constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / kPi;
}

// Wraps an angle into (-pi, pi].
inline double wrap_angle_rad(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

struct Point2 {
  float x_mm = 0.0f;
  float y_mm = 0.0f;
};

struct Point3 {
  float x_mm = 0.0f;
  float y_mm = 0.0f;
  float z_mm = 0.0f;
};

// A planar pose: the robot frame expressed in a node (or world) frame.
struct Pose2 {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_rad = 0.0;
};

// A 6-DOF pose, Z-Y-X convention: R = Rz(yaw) * Ry(pitch) * Rx(roll).
// roll = theta_x, pitch = theta_y, yaw = theta_z in the paper's notation.
struct Pose6 {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double z_mm = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;

  Pose2 planar() const { return Pose2{x_mm, y_mm, yaw_rad}; }
};

// a ∘ b: pose b (given in the frame of a) expressed in a's parent frame.
inline Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta_rad), s = std::sin(a.theta_rad);
  return Pose2{a.x_mm + c * b.x_mm - s * b.y_mm, a.y_mm + s * b.x_mm + c * b.y_mm,
               wrap_angle_rad(a.theta_rad + b.theta_rad)};
}

inline Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.theta_rad), s = std::sin(a.theta_rad);
  return Pose2{-c * a.x_mm - s * a.y_mm, s * a.x_mm - c * a.y_mm, wrap_angle_rad(-a.theta_rad)};
}

// A point given in the frame of pose p, expressed in p's parent frame.
inline Point2 transform(const Pose2& p, const Point2& q) {
  const double c = std::cos(p.theta_rad), s = std::sin(p.theta_rad);
  return Point2{static_cast<float>(p.x_mm + c * q.x_mm - s * q.y_mm),
                static_cast<float>(p.y_mm + s * q.x_mm + c * q.y_mm)};
}

// Even-odd rule with the half-open crossing test: is q inside the simple polygon `vertices` (count >= 3)?
// A point on an edge shared by two polygons of a tiling belongs to exactly one of them. Any vertex type
// with x_mm and y_mm (Point2: float arithmetic; the host's double vertices: double).
template <typename V>
bool polygon_contains(const V* vertices, std::size_t count, const V& q) {
  bool inside = false;
  for (std::size_t i = 0, j = count - 1; i < count; j = i++) {
    const V& a = vertices[i];
    const V& b = vertices[j];
    if ((a.y_mm > q.y_mm) != (b.y_mm > q.y_mm)) {
      const auto x = a.x_mm + (q.y_mm - a.y_mm) * (b.x_mm - a.x_mm) / (b.y_mm - a.y_mm);
      if (q.x_mm < x) inside = !inside;
    }
  }
  return count >= 3 && inside;
}

// Distance from p to the segment a-b and to the boundary of the polygon `vertices` (count >= 1), in double
// precision, for the host's double vertices (world regions, drawn regions).
template <typename V>
double distance_to_segment_mm(const V& p, const V& a, const V& b) {
  const double ex = b.x_mm - a.x_mm, ey = b.y_mm - a.y_mm;
  const double len2 = ex * ex + ey * ey;
  double t = 0.0;
  if (len2 > 0.0) {
    t = ((p.x_mm - a.x_mm) * ex + (p.y_mm - a.y_mm) * ey) / len2;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  }
  return std::hypot(p.x_mm - (a.x_mm + t * ex), p.y_mm - (a.y_mm + t * ey));
}
template <typename V>
double distance_to_boundary_mm(const V* vertices, std::size_t count, const V& p) {
  double best = HUGE_VAL;
  for (std::size_t i = 0, j = count - 1; i < count; j = i++) {
    const double d = distance_to_segment_mm(p, vertices[j], vertices[i]);
    if (d < best) best = d;
  }
  return best;
}

inline bool is_finite(const Point2& p) {
  return std::isfinite(p.x_mm) && std::isfinite(p.y_mm);
}
inline bool is_finite(const Point3& p) {
  return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.z_mm);
}
inline bool is_finite(const Pose2& p) {
  return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.theta_rad);
}

}  // namespace hybridloc::algo
