// The generator's floor plans (generator_plan.h): two rows of rooms on either side of a corridor
// that runs the full width, every room with one door onto the corridor. Look-alike rooms (the
// bedrooms, the offices) have one cell size, one door place and one layout seed.
#include <algorithm>
#include <string>
#include <vector>

#include "generator_plan.h"

namespace hybridloc::sim::gen {
namespace {

constexpr double kOriginMm = kHalfWallMm;  // cells start on the outer walls' centre lines
constexpr double kDoorMm = 900.0;
constexpr double kWideDoorMm = 1200.0;

RoomPlan room(const std::string& name, RoomKind kind, double x0, double y0, double x1, double y1,
              DoorWall door, const std::string& suffix, std::uint64_t layout_seed) {
  RoomPlan r;
  r.name = name;
  r.kind = kind;
  r.cell = Rect{x0, y0, x1, y1};
  r.door_wall = door;
  r.suffix = suffix;
  r.layout_seed = layout_seed;
  return r;
}

// A door of width_mm somewhere along the door wall, kDoorCornerMm clear of both corners.
void set_door(RoomPlan* r, double width_mm, double u0_mm) {
  r->door_u0_mm = u0_mm;
  r->door_u1_mm = u0_mm + width_mm;
}
double door_place(algo::Rng& rng, double interior_width_mm, double width_mm) {
  return snap50(rng.uniform(kDoorCornerMm, interior_width_mm - kDoorCornerMm - width_mm));
}

RoomPlan corridor(double x0, double y0, double x1, double y1) {
  RoomPlan c = room("corridor", RoomKind::kCorridor, x0, y0, x1, y1, DoorWall::kSouth, "cor", 0);
  c.has_door = false;
  return c;
}

// Posters on the corridor's south wall at the middle of every stretch between doors that is long
// enough, at most three; the corridor's west end holds a cabinet.
void corridor_posters(FloorPlan* plan) {
  RoomPlan& c = plan->rooms.back();
  const Rect in = interior_of(c);
  std::vector<std::pair<double, double>> doors;
  for (const RoomPlan& r : plan->rooms) {
    double x0 = 0, x1 = 0, y = 0;
    if (!r.has_door) continue;
    door_in_world(r, &x0, &x1, &y);
    if (y == c.cell.y0_mm) doors.emplace_back(x0, x1);
  }
  std::sort(doors.begin(), doors.end());
  double from = in.x0_mm + 500.0;
  for (const auto& [d0, d1] : doors) {
    if (d0 - from >= 1400.0 && c.wall_posters_u_mm.size() < 3)
      c.wall_posters_u_mm.push_back(snap50((from + d0) / 2) - in.x0_mm);
    from = d1;
  }
  if (in.x1_mm - from >= 1400.0 && c.wall_posters_u_mm.size() < 3)
    c.wall_posters_u_mm.push_back(snap50((from + in.x1_mm) / 2) - in.x0_mm);
}

}  // namespace

FloorPlan apartment_plan(algo::Rng& rng) {
  const int bedrooms = 2 + static_cast<int>(rng.below(2));
  const bool with_bath = rng.uniform() < 0.6;
  const double bed_w = snap50(rng.uniform(3000, 3700));  // cell sizes, on the wall centre lines
  const double north_d = snap50(rng.uniform(3200, 3900));
  const double bath_w = snap50(rng.uniform(2000, 2600));
  const double corridor_d = snap50(rng.uniform(1200, 1600));
  const double south_d = snap50(rng.uniform(3400, 4400));
  const double width = bedrooms * bed_w + (with_bath ? bath_w : 0.0);
  const double living_w = std::min(snap50(width * rng.uniform(0.55, 0.65)), width - 2600.0);
  const int bath_at = static_cast<int>(rng.below(static_cast<std::uint32_t>(bedrooms + 1)));
  const std::uint64_t bedroom_seed = rng.next_u64();

  FloorPlan plan;
  plan.width_mm = width + kWallThicknessMm;
  plan.height_mm = south_d + corridor_d + north_d + kWallThicknessMm;
  const double y0 = kOriginMm, y1 = y0 + south_d, y2 = y1 + corridor_d, y3 = y2 + north_d;
  const double x_end = kOriginMm + width;

  RoomPlan liv = room("living", RoomKind::kLiving, kOriginMm, y0, kOriginMm + living_w, y1, DoorWall::kNorth,
                      "liv", rng.next_u64());
  set_door(&liv, kWideDoorMm, door_place(rng, interior_width_mm(liv), kWideDoorMm));
  RoomPlan kit = room("kitchen", RoomKind::kKitchen, kOriginMm + living_w, y0, x_end, y1, DoorWall::kNorth,
                      "kit", rng.next_u64());
  set_door(&kit, kDoorMm, door_place(rng, interior_width_mm(kit), kDoorMm));
  plan.rooms = {liv, kit};

  const double bedroom_door = door_place(rng, bed_w - kWallThicknessMm, kDoorMm);
  double x = kOriginMm;
  int b = 0;
  for (int slot = 0; slot <= bedrooms; ++slot) {
    if (slot == bath_at && with_bath) {
      RoomPlan bath =
          room("bath", RoomKind::kBath, x, y2, x + bath_w, y3, DoorWall::kSouth, "bath", rng.next_u64());
      set_door(&bath, kDoorMm, door_place(rng, interior_width_mm(bath), kDoorMm));
      plan.rooms.push_back(bath);
      x += bath_w;
    }
    if (b == bedrooms) break;
    ++b;
    RoomPlan bed = room("bedroom" + std::to_string(b), RoomKind::kBedroom, x, y2, x + bed_w, y3,
                        DoorWall::kSouth, "b" + std::to_string(b), bedroom_seed);
    set_door(&bed, kDoorMm, bedroom_door);
    plan.rooms.push_back(bed);
    x += bed_w;
  }
  plan.rooms.push_back(corridor(kOriginMm, y1, x_end, y2));
  corridor_posters(&plan);
  return plan;
}

FloorPlan office_plan(algo::Rng& rng) {
  const int offices = 4 + static_cast<int>(rng.below(5));
  const int south = (offices + 1) / 2, north = offices / 2;
  const double office_w = snap50(rng.uniform(2900, 3500));
  const double office_d = snap50(rng.uniform(3400, 4300));
  const double corridor_d = snap50(rng.uniform(1600, 2000));
  const double meeting_w = snap50(rng.uniform(4000, 5000));
  const double width = south * office_w + meeting_w;
  const std::uint64_t office_seed = rng.next_u64();
  const double office_door = door_place(rng, office_w - kWallThicknessMm, kDoorMm);

  FloorPlan plan;
  plan.width_mm = width + kWallThicknessMm;
  plan.height_mm = 2 * office_d + corridor_d + kWallThicknessMm;
  const double y0 = kOriginMm, y1 = y0 + office_d, y2 = y1 + corridor_d, y3 = y2 + office_d;
  const double x_end = kOriginMm + width;
  int k = 0;
  for (int i = 0; i < south; ++i) {  // south row: doors on their north walls
    const double x = kOriginMm + i * office_w;
    ++k;
    RoomPlan o = room("office" + std::to_string(k), RoomKind::kOffice, x, y0, x + office_w, y1,
                      DoorWall::kNorth, "o" + std::to_string(k), office_seed);
    set_door(&o, kDoorMm, office_door);
    plan.rooms.push_back(o);
  }
  RoomPlan meet = room("meeting", RoomKind::kMeeting, x_end - meeting_w, y0, x_end, y1, DoorWall::kNorth,
                       "meet", rng.next_u64());
  set_door(&meet, kWideDoorMm, door_place(rng, interior_width_mm(meet), kWideDoorMm));
  plan.rooms.push_back(meet);
  for (int i = 0; i < north; ++i) {  // north row: doors on their south walls
    const double x = kOriginMm + i * office_w;
    ++k;
    RoomPlan o = room("office" + std::to_string(k), RoomKind::kOffice, x, y2, x + office_w, y3,
                      DoorWall::kSouth, "o" + std::to_string(k), office_seed);
    set_door(&o, kDoorMm, office_door);
    plan.rooms.push_back(o);
  }
  RoomPlan kit = room("kitchen", RoomKind::kKitchen, kOriginMm + north * office_w, y2, x_end, y3,
                      DoorWall::kSouth, "kit", rng.next_u64());
  set_door(&kit, kDoorMm, door_place(rng, interior_width_mm(kit), kDoorMm));
  plan.rooms.push_back(kit);
  plan.rooms.push_back(corridor(kOriginMm, y1, x_end, y2));
  corridor_posters(&plan);
  return plan;
}

}  // namespace hybridloc::sim::gen
