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

RoomPlan room(const std::string& name, RoomKind kind, double x0_mm, double y0_mm, double x1_mm, double y1_mm,
              DoorWall door, const std::string& suffix, std::uint64_t layout_seed) {
  RoomPlan r;
  r.name = name;
  r.kind = kind;
  r.cell = Rect{x0_mm, y0_mm, x1_mm, y1_mm};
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

RoomPlan corridor(double x0_mm, double y0_mm, double x1_mm, double y1_mm) {
  RoomPlan c = room("corridor", RoomKind::kCorridor, x0_mm, y0_mm, x1_mm, y1_mm, DoorWall::kSouth, "cor", 0);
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
    double x0_mm = 0, x1_mm = 0, y_mm = 0;
    if (!r.has_door) continue;
    door_in_world(r, &x0_mm, &x1_mm, &y_mm);
    if (y_mm == c.cell.y0_mm) doors.emplace_back(x0_mm, x1_mm);
  }
  std::sort(doors.begin(), doors.end());
  double from_mm = in.x0_mm + 500.0;
  for (const auto& [d0_mm, d1_mm] : doors) {
    if (d0_mm - from_mm >= 1400.0 && c.wall_posters_u_mm.size() < 3)
      c.wall_posters_u_mm.push_back(snap50((from_mm + d0_mm) / 2) - in.x0_mm);
    from_mm = d1_mm;
  }
  if (in.x1_mm - from_mm >= 1400.0 && c.wall_posters_u_mm.size() < 3)
    c.wall_posters_u_mm.push_back(snap50((from_mm + in.x1_mm) / 2) - in.x0_mm);
}

}  // namespace

FloorPlan apartment_plan(algo::Rng& rng) {
  const int bedrooms = 2 + static_cast<int>(rng.below(2));
  const bool with_bath = rng.uniform() < 0.6;
  const double bed_w_mm = snap50(rng.uniform(3000, 3700));  // cell sizes, on the wall centre lines
  const double north_d_mm = snap50(rng.uniform(3200, 3900));
  const double bath_w_mm = snap50(rng.uniform(2000, 2600));
  const double corridor_d_mm = snap50(rng.uniform(1200, 1600));
  const double south_d_mm = snap50(rng.uniform(3400, 4400));
  const double width_mm = bedrooms * bed_w_mm + (with_bath ? bath_w_mm : 0.0);
  const double living_w_mm = std::min(snap50(width_mm * rng.uniform(0.55, 0.65)), width_mm - 2600.0);
  const int bath_at = static_cast<int>(rng.below(static_cast<std::uint32_t>(bedrooms + 1)));
  const std::uint64_t bedroom_seed = rng.next_u64();

  FloorPlan plan;
  plan.width_mm = width_mm + kWallThicknessMm;
  plan.height_mm = south_d_mm + corridor_d_mm + north_d_mm + kWallThicknessMm;
  const double y0_mm = kOriginMm, y1_mm = y0_mm + south_d_mm, y2_mm = y1_mm + corridor_d_mm,
               y3_mm = y2_mm + north_d_mm;
  const double x_end_mm = kOriginMm + width_mm;

  RoomPlan liv = room("living", RoomKind::kLiving, kOriginMm, y0_mm, kOriginMm + living_w_mm, y1_mm,
                      DoorWall::kNorth, "liv", rng.next_u64());
  set_door(&liv, kWideDoorMm, door_place(rng, interior_width_mm(liv), kWideDoorMm));
  RoomPlan kit = room("kitchen", RoomKind::kKitchen, kOriginMm + living_w_mm, y0_mm, x_end_mm, y1_mm,
                      DoorWall::kNorth, "kit", rng.next_u64());
  set_door(&kit, kDoorMm, door_place(rng, interior_width_mm(kit), kDoorMm));
  plan.rooms = {liv, kit};

  const double bedroom_door = door_place(rng, bed_w_mm - kWallThicknessMm, kDoorMm);
  double x_mm = kOriginMm;
  int b = 0;
  for (int slot = 0; slot <= bedrooms; ++slot) {
    if (slot == bath_at && with_bath) {
      RoomPlan bath = room("bath", RoomKind::kBath, x_mm, y2_mm, x_mm + bath_w_mm, y3_mm, DoorWall::kSouth,
                           "bath", rng.next_u64());
      set_door(&bath, kDoorMm, door_place(rng, interior_width_mm(bath), kDoorMm));
      plan.rooms.push_back(bath);
      x_mm += bath_w_mm;
    }
    if (b == bedrooms) break;
    ++b;
    RoomPlan bed = room("bedroom" + std::to_string(b), RoomKind::kBedroom, x_mm, y2_mm, x_mm + bed_w_mm,
                        y3_mm, DoorWall::kSouth, "b" + std::to_string(b), bedroom_seed);
    set_door(&bed, kDoorMm, bedroom_door);
    plan.rooms.push_back(bed);
    x_mm += bed_w_mm;
  }
  plan.rooms.push_back(corridor(kOriginMm, y1_mm, x_end_mm, y2_mm));
  corridor_posters(&plan);
  return plan;
}

FloorPlan office_plan(algo::Rng& rng) {
  const int offices = 4 + static_cast<int>(rng.below(5));
  const int south = (offices + 1) / 2, north = offices / 2;
  const double office_w_mm = snap50(rng.uniform(2900, 3500));
  const double office_d_mm = snap50(rng.uniform(3400, 4300));
  const double corridor_d_mm = snap50(rng.uniform(1600, 2000));
  const double meeting_w_mm = snap50(rng.uniform(4000, 5000));
  const double width_mm = south * office_w_mm + meeting_w_mm;
  const std::uint64_t office_seed = rng.next_u64();
  const double office_door = door_place(rng, office_w_mm - kWallThicknessMm, kDoorMm);

  FloorPlan plan;
  plan.width_mm = width_mm + kWallThicknessMm;
  plan.height_mm = 2 * office_d_mm + corridor_d_mm + kWallThicknessMm;
  const double y0_mm = kOriginMm, y1_mm = y0_mm + office_d_mm, y2_mm = y1_mm + corridor_d_mm,
               y3_mm = y2_mm + office_d_mm;
  const double x_end_mm = kOriginMm + width_mm;
  int k = 0;
  // One row of offices between y_lo_mm and y_hi_mm, numbered on from k, doors on `wall`.
  auto office_row = [&](int count, double y_lo_mm, double y_hi_mm, DoorWall wall) {
    for (int i = 0; i < count; ++i) {
      const double x_mm = kOriginMm + i * office_w_mm;
      ++k;
      RoomPlan o = room("office" + std::to_string(k), RoomKind::kOffice, x_mm, y_lo_mm, x_mm + office_w_mm,
                        y_hi_mm, wall, "o" + std::to_string(k), office_seed);
      set_door(&o, kDoorMm, office_door);
      plan.rooms.push_back(o);
    }
  };
  office_row(south, y0_mm, y1_mm, DoorWall::kNorth);  // south row: doors on their north walls
  RoomPlan meet = room("meeting", RoomKind::kMeeting, x_end_mm - meeting_w_mm, y0_mm, x_end_mm, y1_mm,
                       DoorWall::kNorth, "meet", rng.next_u64());
  set_door(&meet, kWideDoorMm, door_place(rng, interior_width_mm(meet), kWideDoorMm));
  plan.rooms.push_back(meet);
  office_row(north, y2_mm, y3_mm, DoorWall::kSouth);  // north row: doors on their south walls
  RoomPlan kit = room("kitchen", RoomKind::kKitchen, kOriginMm + north * office_w_mm, y2_mm, x_end_mm, y3_mm,
                      DoorWall::kSouth, "kit", rng.next_u64());
  set_door(&kit, kDoorMm, door_place(rng, interior_width_mm(kit), kDoorMm));
  plan.rooms.push_back(kit);
  plan.rooms.push_back(corridor(kOriginMm, y1_mm, x_end_mm, y2_mm));
  corridor_posters(&plan);
  return plan;
}

}  // namespace hybridloc::sim::gen
