// Test helper: scans ray-cast by hand in a box room (with an optional pillar), for recordings made
// without a simulator. Header-only; used by tests/mapping.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::test {

struct Box {
  double x0_mm, y0_mm, x1_mm, y1_mm;
};

// Distance along the ray (px, py) + t (dx, dy) to where it leaves `room` (it starts inside), or to where
// it enters `pillar` when that is nearer; pillar.x0_mm > pillar.x1_mm: no pillar.
inline double ray_mm(double px, double py, double dx, double dy, const Box& room, const Box& pillar) {
  double t = 1e12;
  if (dx > 1e-12) t = std::min(t, (room.x1_mm - px) / dx);
  if (dx < -1e-12) t = std::min(t, (room.x0_mm - px) / dx);
  if (dy > 1e-12) t = std::min(t, (room.y1_mm - py) / dy);
  if (dy < -1e-12) t = std::min(t, (room.y0_mm - py) / dy);
  if (pillar.x0_mm < pillar.x1_mm) {  // slabs: the last entry before the first exit
    double enter = -1e12, leave = 1e12;
    const double p[2] = {px, py}, d[2] = {dx, dy};
    const double lo[2] = {pillar.x0_mm, pillar.y0_mm}, hi[2] = {pillar.x1_mm, pillar.y1_mm};
    bool misses = false;
    for (int k = 0; k < 2; ++k) {
      if (std::fabs(d[k]) < 1e-12) {
        misses = misses || p[k] < lo[k] || p[k] > hi[k];
        continue;
      }
      const double a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
      enter = std::max(enter, std::min(a, b));
      leave = std::min(leave, std::max(a, b));
    }
    if (!misses && enter <= leave && enter > 0.0) t = std::min(t, enter);
  }
  return t;
}

// A 360° scan every 0.5° in the robot frame of `pose` (map frame).
inline std::vector<algo::Point2> scan_at(const algo::Pose2& pose, const Box& room,
                                         const Box& pillar = Box{1.0, 0.0, 0.0, 0.0}) {
  std::vector<algo::Point2> points;
  for (int k = 0; k < 720; ++k) {
    const double a = algo::deg_to_rad(0.5 * k);
    const double r = ray_mm(pose.x_mm, pose.y_mm, std::cos(pose.theta_rad + a), std::sin(pose.theta_rad + a),
                            room, pillar);
    points.push_back(algo::Point2{static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
  }
  return points;
}

}  // namespace hybridloc::test
