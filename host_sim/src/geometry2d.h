// Private 2D geometry helpers of host_sim (world frame, millimetres): polygon
// area, point-to-segment distance, distance to a polygon's boundary. Not part of
// the public API; included only by host_sim/src/*.cpp.
#pragma once

#include <cmath>

#include "hybridloc/sim/world.h"

namespace hybridloc::sim::detail {

inline double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

// Signed area (positive when counter-clockwise), mm².
double signed_area_mm2(const Polygon& p);

// Distance from p to the segment a-b, mm.
double distance_to_segment_mm(const Vec2& p, const Vec2& a, const Vec2& b);

// Smallest distance from p to the polygon's boundary, mm.
double distance_to_boundary_mm(const Polygon& poly, const Vec2& p);

}  // namespace hybridloc::sim::detail
