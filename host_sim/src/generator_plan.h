// The world generator's floor plan (world_generator.cpp): rooms as rectangular cells on the wall
// centre lines, each with one door on its door wall, and the contents of a room in the room's own
// frame. Private to host_sim/src.
//
// Room frame: origin at the interior corner on the door wall, u along the door wall, v from the
// door wall into the room; the interior is [0, width] x [0, depth]. A room whose door wall is its
// south side has u = +x, v = +y; one whose door wall is its north side is turned by 180 degrees
// (u = -x, v = -y), so rooms with the same contents look the same from inside whatever the side.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim::gen {

inline constexpr double kWallThicknessMm = 100.0;
inline constexpr double kHalfWallMm = kWallThicknessMm / 2.0;
inline constexpr double kWallHeightMm = 2500.0;
// Furniture keeps out of the doorway: nothing stands within this depth in front of a door wall...
inline constexpr double kDoorZoneDepthMm = 1200.0;
// ...and a door starts at least this far from the interior corners of its wall.
inline constexpr double kDoorCornerMm = 600.0;

struct Rect {
  double x0_mm = 0.0, y0_mm = 0.0, x1_mm = 0.0, y1_mm = 0.0;
  double width_mm() const { return x1_mm - x0_mm; }
  double height_mm() const { return y1_mm - y0_mm; }
};

enum class RoomKind : std::uint8_t { kLiving, kKitchen, kBedroom, kBath, kCorridor, kOffice, kMeeting };
enum class DoorWall : std::uint8_t { kSouth, kNorth };

struct RoomPlan {
  std::string name;  // the node name
  RoomKind kind = RoomKind::kLiving;
  Rect cell;  // on the wall centre lines: the node's region
  DoorWall door_wall = DoorWall::kSouth;
  double door_u0_mm = 0.0, door_u1_mm = 0.0;  // the door along the door wall, room frame
  // Rooms with the same layout_seed get the same furniture and node pose in their own frame.
  std::uint64_t layout_seed = 0;
  std::string suffix;    // makes the labels of the objects that differ between look-alike rooms unique
  bool has_door = true;  // false: the corridor (the other rooms open onto it)
  std::vector<double> wall_posters_u_mm;  // corridor: posters on its south wall, clear of the doors
};

// The room's interior (the cell less half a wall on each side) and its frame.
Rect interior_of(const RoomPlan& r);
double interior_width_mm(const RoomPlan& r);  // along u
double interior_depth_mm(const RoomPlan& r);  // along v
Vec2 to_world(const RoomPlan& r, double u_mm, double v_mm);
double yaw_to_world_deg(const RoomPlan& r, double yaw_local_deg);
// The door on the wall centre line, world frame: x interval at y = door_line_y.
void door_in_world(const RoomPlan& r, double* x0_mm, double* x1_mm, double* line_y_mm);

// The floor plans: the rooms, their cells tiling [50, width - 50] x [50, height - 50] (the outer
// walls fill the 100 mm border), and the footprint.
struct FloorPlan {
  std::vector<RoomPlan> rooms;
  double width_mm = 0.0, height_mm = 0.0;
};
FloorPlan apartment_plan(algo::Rng& rng);
FloorPlan office_plan(algo::Rng& rng);
inline double snap50(double mm) {
  return 50.0 * static_cast<double>(static_cast<long>(mm / 50.0 + 0.5));
}

// Contents of one room in its frame.
struct LocalBox {  // furniture: a prism over [u0, u1] x [v0, v1]
  std::string name;
  double u0_mm, v0_mm, u1_mm, v1_mm, height_mm;
};
struct LocalObject {
  std::string label;  // objects that share a label are one model (twins)
  ObjectKind kind = ObjectKind::kPanel;
  double u_mm = 0.0, v_mm = 0.0, base_z_mm = 0.0, yaw_deg = 0.0;
  double width_mm = 0.0, depth_mm = 0.0, height_mm = 0.0;
};
struct RoomContents {
  std::vector<LocalBox> furniture;
  std::vector<LocalObject> objects;
};

// Fills a room of that kind; rng draws the layout. Furniture stands beyond kDoorZoneDepthMm or on
// the door wall clear of the door.
RoomContents furnish(const RoomPlan& room, algo::Rng& rng);

// Walls along every cell side, 100 mm thick and centred on it, with the doors cut out.
std::vector<Obstacle> build_walls(const std::vector<RoomPlan>& rooms);

// One appearance per label: the first object with a label fixes its size; every label gets its own
// appearance seed, feature count and picture (from the shared textures folder while they last).
class Catalog {
 public:
  explicit Catalog(algo::Rng& rng);
  // The world object for a local object placed in a room (size and looks from the label's entry).
  ObjectSpec place(const RoomPlan& room, const LocalObject& o);

 private:
  struct Look {
    ObjectKind kind;
    double width_mm, depth_mm, height_mm;
    int features;
    std::uint32_t seed;
    std::string texture;
  };
  algo::Rng& rng_;
  std::vector<std::string> pictures_;  // still unused, in a seed-dependent order
  std::map<std::string, Look> looks_;
};

}  // namespace hybridloc::sim::gen
