// `hybridloc-sim generate`: a random apartment or office (world_generator.h). The floor plan comes
// from generator_layouts.cpp, the walls from generator_walls.cpp, the room contents from
// generator_furniture.cpp; here they are put into one World with a node per room, the people, the
// home's lasers and camera, and the result is checked with the world reader.
#include "hybridloc/sim/world_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "generator_plan.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/hal/scan_merger.h"

namespace hybridloc::sim {
namespace {

using gen::LocalBox;
using gen::RoomContents;
using gen::RoomPlan;

constexpr double kNodeClearanceMm = 500.0;    // node point to furniture and walls
constexpr double kPersonClearanceMm = 700.0;  // a person leaves room to walk past
constexpr double kPersonRadiusMm = 200.0;

// Distance from (u, v) to the nearest wall or furniture of a room (room frame).
double clearance_mm(const RoomContents& c, double w_mm, double d_mm, double u_mm, double v_mm) {
  double best = std::min(std::min(u_mm, w_mm - u_mm), std::min(v_mm, d_mm - v_mm));
  for (const LocalBox& b : c.furniture) {
    const double du_mm = std::max({b.u0_mm - u_mm, 0.0, u_mm - b.u1_mm});
    const double dv_mm = std::max({b.v0_mm - v_mm, 0.0, v_mm - b.v1_mm});
    best = std::min(best, std::hypot(du_mm, dv_mm));
  }
  return best;
}

// The free point nearest the room's centre (50 mm grid); the room's own frame, so look-alike rooms
// get the same node pose relative to the room.
bool node_point(const RoomContents& c, double w_mm, double d_mm, double* u_out_mm, double* v_out_mm) {
  double best_mm = std::numeric_limits<double>::infinity();  // to the centre
  for (double u_mm = 50.0; u_mm < w_mm; u_mm += 50.0) {
    for (double v_mm = 50.0; v_mm < d_mm; v_mm += 50.0) {
      const double to_centre_mm = std::hypot(u_mm - w_mm / 2, v_mm - d_mm / 2);
      if (to_centre_mm < best_mm && clearance_mm(c, w_mm, d_mm, u_mm, v_mm) >= kNodeClearanceMm) {
        best_mm = to_centre_mm;
        *u_out_mm = u_mm;
        *v_out_mm = v_mm;
      }
    }
  }
  return std::isfinite(best_mm);
}

Obstacle furniture_obstacle(const RoomPlan& r, const LocalBox& b) {
  const Vec2 p = gen::to_world(r, b.u0_mm, b.v0_mm);
  const Vec2 q = gen::to_world(r, b.u1_mm, b.v1_mm);
  const double x0_mm = std::min(p.x_mm, q.x_mm), x1_mm = std::max(p.x_mm, q.x_mm);
  const double y0_mm = std::min(p.y_mm, q.y_mm), y1_mm = std::max(p.y_mm, q.y_mm);
  Obstacle o;
  o.name = r.name + "_" + b.name;
  o.height_mm = b.height_mm;
  o.shape.vertices_mm = {Vec2{x0_mm, y0_mm}, Vec2{x1_mm, y0_mm}, Vec2{x1_mm, y1_mm}, Vec2{x0_mm, y1_mm}};
  return o;
}

LaserSpec home_laser(const hal::LaserMount& m) {  // as builtin_home()'s: the robot's
  LaserSpec l;
  l.mount = algo::Pose2{m.x_mm, m.y_mm, m.theta_rad};
  return l;
}

// People in the largest room: out of its door zone, clear of furniture, the node and each other.
void place_people(const GeneratorOptions& opt, const std::vector<RoomPlan>& rooms,
                  const std::vector<RoomContents>& contents, const std::vector<Vec2>& node_uv, algo::Rng& rng,
                  World* w) {
  std::size_t big = 0;
  double big_area_mm2 = -1.0;
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const double a_mm2 = gen::interior_width_mm(rooms[i]) * gen::interior_depth_mm(rooms[i]);
    if (rooms[i].kind != gen::RoomKind::kCorridor && a_mm2 > big_area_mm2) {
      big = i;
      big_area_mm2 = a_mm2;
    }
  }
  const RoomPlan& r = rooms[big];
  const double w_mm = gen::interior_width_mm(r), d_mm = gen::interior_depth_mm(r);
  std::vector<Vec2> placed;  // room frame
  for (int attempt = 0; attempt < 2000 && static_cast<int>(placed.size()) < opt.people; ++attempt) {
    const double u_mm = gen::snap50(rng.uniform(0.0, w_mm));
    const double v_mm = gen::snap50(rng.uniform(gen::kDoorZoneDepthMm, d_mm));
    bool ok = clearance_mm(contents[big], w_mm, d_mm, u_mm, v_mm) >= kPersonClearanceMm &&
              std::hypot(u_mm - node_uv[big].x_mm, v_mm - node_uv[big].y_mm) >= 1000.0;
    for (const Vec2& q : placed) ok = ok && std::hypot(u_mm - q.x_mm, v_mm - q.y_mm) >= 900.0;
    if (!ok) continue;
    placed.push_back(Vec2{u_mm, v_mm});
    const Vec2 p = gen::to_world(r, u_mm, v_mm);
    w->people.push_back(PersonSpec{p.x_mm, p.y_mm, kPersonRadiusMm, 1750.0});
  }
}

}  // namespace

const char* world_kind_name(WorldKind kind) {
  return kind == WorldKind::kOffice ? "office" : "apartment";
}

bool parse_world_kind(const std::string& name, WorldKind* kind) {
  if (name == "apartment") {
    *kind = WorldKind::kApartment;
  } else if (name == "office") {
    *kind = WorldKind::kOffice;
  } else {
    return false;
  }
  return true;
}

bool generate_world(const GeneratorOptions& opt, World* out, std::string* error) {
  algo::Rng rng(opt.seed * 0x9E3779B97F4A7C15ull + (opt.kind == WorldKind::kOffice ? 2u : 1u));
  const gen::FloorPlan plan =
      opt.kind == WorldKind::kOffice ? gen::office_plan(rng) : gen::apartment_plan(rng);
  World w;
  w.name = std::string(world_kind_name(opt.kind)) + "_" + std::to_string(opt.seed);
  w.width_mm = plan.width_mm;
  w.height_mm = plan.height_mm;
  w.clutter_seed = static_cast<std::uint32_t>(rng.next_u64() >> 32);
  w.lasers = {home_laser(hal::kRobotLaserMounts[0]), home_laser(hal::kRobotLaserMounts[1])};
  w.obstacles = gen::build_walls(plan.rooms);

  gen::Catalog catalog(rng);
  std::vector<RoomContents> contents;
  std::vector<Vec2> node_uv;  // room frame
  for (const RoomPlan& r : plan.rooms) {
    algo::Rng layout(r.layout_seed != 0 ? r.layout_seed : rng.next_u64());
    contents.push_back(gen::furnish(r, layout));
    const RoomContents& c = contents.back();
    for (const LocalBox& b : c.furniture) w.obstacles.push_back(furniture_obstacle(r, b));
    for (const gen::LocalObject& o : c.objects) w.objects.push_back(catalog.place(r, o));
    const double w_mm = gen::interior_width_mm(r), d_mm = gen::interior_depth_mm(r);
    double u_mm = w_mm / 2, v_mm = d_mm / 2;
    if (!node_point(c, w_mm, d_mm, &u_mm, &v_mm)) {
      *error = "room '" + r.name + "' has no free place for its node";
      return false;
    }
    node_uv.push_back(Vec2{u_mm, v_mm});
    NodeSpec n;
    n.name = r.name;
    const Vec2 p = gen::to_world(r, u_mm, v_mm);
    const double theta_deg = r.kind == gen::RoomKind::kCorridor ? 0.0 : gen::yaw_to_world_deg(r, 90.0);
    n.pose = algo::Pose2{p.x_mm, p.y_mm, algo::deg_to_rad(theta_deg)};
    n.region.vertices_mm = {Vec2{r.cell.x0_mm, r.cell.y0_mm}, Vec2{r.cell.x1_mm, r.cell.y0_mm},
                            Vec2{r.cell.x1_mm, r.cell.y1_mm}, Vec2{r.cell.x0_mm, r.cell.y1_mm}};
    w.nodes.push_back(n);
  }
  place_people(opt, plan.rooms, contents, node_uv, rng, &w);

  // What the reader refuses (capacities of the localizer, labels, appearances) is refused here too.
  World back;
  if (!parse_world(format_world(w), w.name, &back, error)) return false;
  *out = back;
  return true;
}

}  // namespace hybridloc::sim
