// What stands in a generated room, in the room's frame (generator_plan.h). Furniture keeps out of
// the door zone (v < kDoorZoneDepthMm); pictures hang on the walls, small objects stand on the
// furniture. Labels without the room's suffix are models shared by rooms (twins); labels with it
// belong to this room only. Sizes of shared models are constants or come from the layout draws, so
// every room that shows a model shows it at one size.
#include <string>

#include "generator_plan.h"

namespace hybridloc::sim::gen {
namespace {

constexpr double kPanelDepthMm = 20.0;
constexpr double kWallGapMm = 2.0;  // between a wall and the back of what hangs on it
constexpr ObjectKind kBox = ObjectKind::kBox;
constexpr ObjectKind kPanel = ObjectKind::kPanel;

// Collects the contents in an unmirrored room frame; `mirror` flips u (left and right walls swap).
struct Builder {
  double w_mm, d_mm;
  bool mirror;
  RoomContents c;

  void box(const char* name, double u0_mm, double v0_mm, double u1_mm, double v1_mm, double height_mm) {
    if (mirror) {
      const double t = u0_mm;
      u0_mm = w_mm - u1_mm;
      u1_mm = w_mm - t;
    }
    c.furniture.push_back(LocalBox{name, u0_mm, v0_mm, u1_mm, v1_mm, height_mm});
  }
  void object(const std::string& label, ObjectKind kind, double u_mm, double v_mm, double z_mm,
              double yaw_deg, double width_mm, double depth_mm, double height_mm) {
    if (mirror) {
      u_mm = w_mm - u_mm;
      yaw_deg = 180.0 - yaw_deg;
    }
    c.objects.push_back(LocalObject{label, kind, u_mm, v_mm, z_mm, yaw_deg, width_mm, depth_mm, height_mm});
  }
  // Pictures on the back wall (v = depth, facing -v), the left (u = 0, facing +u) and the right
  // wall (u = width, facing -u), and the door wall (v = 0, facing +v); z is the bottom edge.
  void on_back(const std::string& label, double u_mm, double z_mm, double width_mm, double height_mm) {
    object(label, kPanel, u_mm, d_mm - kWallGapMm - kPanelDepthMm / 2, z_mm, -90.0, width_mm, kPanelDepthMm,
           height_mm);
  }
  void on_left(const std::string& label, double v_mm, double z_mm, double width_mm, double height_mm) {
    object(label, kPanel, kWallGapMm + kPanelDepthMm / 2, v_mm, z_mm, 0.0, width_mm, kPanelDepthMm,
           height_mm);
  }
  void on_right(const std::string& label, double v_mm, double z_mm, double width_mm, double height_mm) {
    object(label, kPanel, w_mm - kWallGapMm - kPanelDepthMm / 2, v_mm, z_mm, 180.0, width_mm, kPanelDepthMm,
           height_mm);
  }
  void on_door_wall(const std::string& label, double u_mm, double z_mm, double width_mm, double height_mm) {
    object(label, kPanel, u_mm, kWallGapMm + kPanelDepthMm / 2, z_mm, 90.0, width_mm, kPanelDepthMm,
           height_mm);
  }
};

void bedroom(Builder& b, const std::string& sfx, algo::Rng& rng) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  const double bed_w_mm = snap50(rng.uniform(1400, 1600));
  const double wardrobe_w_mm = snap50(rng.uniform(1000, 1300));
  b.box("bed", 0, d_mm - 1950, bed_w_mm, d_mm, 550);
  b.box("nightstand", bed_w_mm + 50, d_mm - 450, bed_w_mm + 500, d_mm, 600);
  b.box("wardrobe", w_mm - 600, d_mm - wardrobe_w_mm, w_mm, d_mm, 2000);
  b.object("lamp", kBox, bed_w_mm + 275, d_mm - 225, 600, -90, 300, 300, 450);  // twin in every bedroom
  b.on_back("poster_" + sfx, bed_w_mm / 2, 1000, 900, 600);
  b.on_left("picture_" + sfx, snap50((d_mm - 1950) / 2 + 300), 1100, 700, 500);
}

void living(Builder& b, const std::string& sfx, algo::Rng& rng) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  const double tv_u_mm = snap50(w_mm * rng.uniform(0.3, 0.45));
  b.box("tv_stand", tv_u_mm - 600, d_mm - 450, tv_u_mm + 600, d_mm, 500);
  b.object("tv_" + sfx, kPanel, tv_u_mm, d_mm - 240, 520, -90, 1100, 80, 650);
  b.box("sofa", tv_u_mm - 900, 1250, tv_u_mm + 900, 1900, 800);
  b.box("shelves", w_mm - 400, 1300, w_mm, d_mm - 300, 1800);
  b.object("books_" + sfx, kPanel, w_mm - 400 - kWallGapMm - kPanelDepthMm / 2, (d_mm + 1000) / 2, 900, 180,
           1200, kPanelDepthMm, 600);
  b.on_left("painting_" + sfx, snap50(d_mm * 0.55), 1100, 900, 700);
}

void kitchen(Builder& b, const std::string& sfx) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  b.box("counter", 0, d_mm - 600, w_mm - 700, d_mm, 900);
  b.box("fridge", w_mm - 700, d_mm - 700, w_mm, d_mm, 1800);
  b.object("coffee_" + sfx, kBox, 450, d_mm - 300, 900, -90, 400, 350, 450);
  b.object("microwave_" + sfx, kBox, w_mm - 1050, d_mm - 300, 900, -90, 500, 350, 300);
  b.on_left("poster_" + sfx, 1700, 1000, 700, 900);
  b.on_right("clock", 1500, 1500, 400, 400);  // twin: the same clock in the bath
}

void bath(Builder& b, const std::string& sfx) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  b.box("bathtub", 0, d_mm - 1700, 750, d_mm, 550);
  b.box("sink", w_mm - 500, 1300, w_mm, 2000, 850);
  b.on_right("mirror_" + sfx, 1650, 1100, 600, 700);
  b.on_back("clock", (750 + w_mm) / 2, 1500, 400, 400);
  b.on_left("picture_" + sfx, 900, 1100, 600, 800);
}

void office(Builder& b, const std::string& sfx) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  b.box("desk", w_mm - 1600, d_mm - 800, w_mm, d_mm, 750);
  b.object("monitor", kPanel, w_mm - 800, d_mm - 300, 750, -90, 550, 60, 350);  // twin in every office
  b.box("cabinet", 0, 1300, 450, 2500, 1800);
  b.object("binders", kPanel, 450 + kWallGapMm + kPanelDepthMm / 2, 1900, 900, 0, 1000, kPanelDepthMm, 700);
  b.on_back("poster_" + sfx, (w_mm - 1600) / 2, 1200, 800, 600);
}

void meeting(Builder& b, const std::string& sfx) {
  const double w_mm = b.w_mm, d_mm = b.d_mm;
  b.box("table", w_mm / 2 - 1100, d_mm - 1800, w_mm / 2 + 1100, d_mm - 900, 750);
  b.on_back("whiteboard_" + sfx, w_mm / 2, 900, 1600, 1000);
  b.on_left("screen_" + sfx, d_mm / 2 + 200, 1000, 1200, 700);
  b.on_right("painting_" + sfx, d_mm / 2, 1100, 900, 700);
}

void corridor(Builder& b, const RoomPlan& room, const std::string& sfx) {
  const double d_mm = b.d_mm;
  b.box("cabinet", 0, 150, 400, d_mm - 150, 900);
  b.on_left("notice_" + sfx, d_mm / 2, 1100, 700, 500);
  b.on_right("sign_" + sfx, d_mm / 2, 1000, 700, 900);
  int k = 0;
  for (double u : room.wall_posters_u_mm)
    b.on_door_wall("wall_" + sfx + std::to_string(k++), u, 1100, 500, 700);
}

}  // namespace

RoomContents furnish(const RoomPlan& room, algo::Rng& rng) {
  Builder b{interior_width_mm(room), interior_depth_mm(room), false, {}};
  if (room.kind != RoomKind::kCorridor) b.mirror = rng.uniform() < 0.5;
  switch (room.kind) {
    case RoomKind::kBedroom:
      bedroom(b, room.suffix, rng);
      break;
    case RoomKind::kLiving:
      living(b, room.suffix, rng);
      break;
    case RoomKind::kKitchen:
      kitchen(b, room.suffix);
      break;
    case RoomKind::kBath:
      bath(b, room.suffix);
      break;
    case RoomKind::kOffice:
      office(b, room.suffix);
      break;
    case RoomKind::kMeeting:
      meeting(b, room.suffix);
      break;
    case RoomKind::kCorridor:
      corridor(b, room, room.suffix);
      break;
  }
  return b.c;
}

}  // namespace hybridloc::sim::gen
