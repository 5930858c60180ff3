// The generated world's walls (generator_plan.h): every cell side becomes a 100 mm wall centred on
// it; sides shared by two rooms are merged; doors are cut out. A wall end that meets another wall
// runs on by half a wall so corners and junctions are closed; an end at a door stops at the door.
#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "generator_plan.h"

namespace hybridloc::sim::gen {
namespace {

struct Interval {
  double a_mm, b_mm;
};

// Intervals on one line: the merged union of `parts` less every door.
std::vector<Interval> cut(std::vector<Interval> parts, const std::vector<Interval>& doors) {
  std::sort(parts.begin(), parts.end(), [](const Interval& l, const Interval& r) { return l.a_mm < r.a_mm; });
  std::vector<Interval> merged;
  for (const Interval& p : parts) {
    if (!merged.empty() && p.a_mm <= merged.back().b_mm) {
      merged.back().b_mm = std::max(merged.back().b_mm, p.b_mm);
    } else {
      merged.push_back(p);
    }
  }
  for (const Interval& d : doors) {
    std::vector<Interval> next;
    for (const Interval& m : merged) {
      if (d.b_mm <= m.a_mm || d.a_mm >= m.b_mm) {
        next.push_back(m);
        continue;
      }
      if (d.a_mm > m.a_mm) next.push_back(Interval{m.a_mm, d.a_mm});
      if (d.b_mm < m.b_mm) next.push_back(Interval{d.b_mm, m.b_mm});
    }
    merged = std::move(next);
  }
  return merged;
}

bool at_door(double end_mm, const std::vector<Interval>& doors) {
  for (const Interval& d : doors) {
    if (end_mm == d.a_mm || end_mm == d.b_mm) return true;
  }
  return false;
}

Obstacle wall(const std::string& name, double x0_mm, double y0_mm, double x1_mm, double y1_mm) {
  Obstacle o;
  o.name = name;
  o.height_mm = kWallHeightMm;
  o.shape.vertices_mm = {Vec2{x0_mm, y0_mm}, Vec2{x1_mm, y0_mm}, Vec2{x1_mm, y1_mm}, Vec2{x0_mm, y1_mm}};
  return o;
}

}  // namespace

std::vector<Obstacle> build_walls(const std::vector<RoomPlan>& rooms) {
  std::map<double, std::vector<Interval>> horizontal, vertical;  // by y, by x
  std::map<double, std::vector<Interval>> h_doors;
  for (const RoomPlan& r : rooms) {
    const Rect& c = r.cell;
    horizontal[c.y0_mm].push_back(Interval{c.x0_mm, c.x1_mm});
    horizontal[c.y1_mm].push_back(Interval{c.x0_mm, c.x1_mm});
    vertical[c.x0_mm].push_back(Interval{c.y0_mm, c.y1_mm});
    vertical[c.x1_mm].push_back(Interval{c.y0_mm, c.y1_mm});
    if (r.has_door) {
      double x0_mm = 0, x1_mm = 0, y_mm = 0;
      door_in_world(r, &x0_mm, &x1_mm, &y_mm);
      h_doors[y_mm].push_back(Interval{x0_mm, x1_mm});
    }
  }
  std::vector<Obstacle> walls;
  int k = 0;
  for (const auto& [y_mm, parts] : horizontal) {
    const std::vector<Interval>& doors = h_doors[y_mm];
    for (const Interval& s : cut(parts, doors)) {
      const double a_mm = at_door(s.a_mm, doors) ? s.a_mm : s.a_mm - kHalfWallMm;
      const double b_mm = at_door(s.b_mm, doors) ? s.b_mm : s.b_mm + kHalfWallMm;
      walls.push_back(
          wall("wall_h" + std::to_string(k++), a_mm, y_mm - kHalfWallMm, b_mm, y_mm + kHalfWallMm));
    }
  }
  k = 0;
  for (const auto& [x_mm, parts] : vertical) {
    for (const Interval& s : cut(parts, {})) {
      walls.push_back(wall("wall_v" + std::to_string(k++), x_mm - kHalfWallMm, s.a_mm + kHalfWallMm,
                           x_mm + kHalfWallMm, s.b_mm - kHalfWallMm));
    }
  }
  return walls;
}

}  // namespace hybridloc::sim::gen
