// The built-in world "home" (paper Fig. 5b): 10 m x 5 m, five areas, 14 objects.
// One character is 125 mm across and 250 mm up; '#' walls (2.5 m), '=' furniture
// the lasers see, '.' a pouf below the lasers, A-N objects, 0-4 node points
// (0 bedroom1, 1 hall, 2 living, 3 kitchen, 4 bedroom2).
//
// y=5000 ########K#######################################################################
//        #=================L=   ##================N==   #========I===========H==========#
//        #===================   ##===================   #===============================#
//        #===============       ##===============       #                         ======#
//        #===============   ====#M===============   ====#J                              #
//        #                  ====##                  ====#                               #
//        #          0       ====##         4        ====#              3                #
//        #                  ====##                  ====#                               #
//        #########      ##################     #################            #############
//        #===                   ##                                               G      #
//        #===                   C#                                                   ===#
//        #===                   ##    ==============                                 ===#
//        #===                         ==============                                 ===#
//        #           1                ==============               ==========        ===#
//        #                                              2          =====E====        F==#
//        A                                                         ==========        ===#
//        #                      ##                         .....   ==========        ===#
//        #                      ##                         .....                     ===#
//        #            ========= ##      =====D====         .....                     ===#
// y=0    #################B##############################################################
//        x=0                     x=3000                  x=6000                    x=10000
//
// The two bedrooms are translated copies (same size, door, furniture and node
// pose relative to the room): their layouts alone are alike. C and J are two
// copies of one poster (same appearance seed and size, different labels) for the
// feature-level camera; the rendered camera paints them with different pictures
// (one per object: objects that share a picture must share a label).
#include <string>
#include <utility>

#include "hybridloc/hal/scan_merger.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {
namespace {

Polygon rect(double x0, double y0, double x1, double y1) {
  return Polygon{{Vec2{x0, y0}, Vec2{x1, y0}, Vec2{x1, y1}, Vec2{x0, y1}}};
}

Obstacle obstacle(const char* name, double height_mm, Polygon shape) {
  Obstacle o;
  o.name = name;
  o.height_mm = height_mm;
  o.shape = std::move(shape);
  return o;
}

ObjectSpec object(const char* label, ObjectKind kind, double x_mm, double y_mm, double base_z_mm,
                  double yaw_deg, double width_mm, double depth_mm, double height_mm, int features,
                  std::uint32_t seed) {
  ObjectSpec o;
  o.label = label;
  o.kind = kind;
  o.x_mm = x_mm;
  o.y_mm = y_mm;
  o.base_z_mm = base_z_mm;
  o.yaw_rad = algo::deg_to_rad(yaw_deg);
  o.width_mm = width_mm;
  o.depth_mm = depth_mm;
  o.height_mm = height_mm;
  o.feature_count = features;
  o.appearance_seed = seed;
  return o;
}

NodeSpec node(const char* name, double x_mm, double y_mm, double theta_deg, Polygon region) {
  NodeSpec n;
  n.name = name;
  n.pose = algo::Pose2{x_mm, y_mm, algo::deg_to_rad(theta_deg)};
  n.region = std::move(region);
  return n;
}

LaserSpec laser(const hal::LaserMount& m) {
  LaserSpec l;
  l.mount = algo::Pose2{m.x_mm, m.y_mm, m.theta_rad};
  l.height_mm = 300.0;
  l.fov_deg = 180.0;
  l.step_deg = 0.5;
  l.max_range_mm = 8000.0;
  l.noise_sigma_mm = 10.0;
  l.spurious_rate = 0.01;
  return l;
}

constexpr double kWallMm = 2500.0;  // wall height
constexpr ObjectKind kBox = ObjectKind::kBox;
constexpr ObjectKind kPanel = ObjectKind::kPanel;

// Furniture of a bedroom whose interior starts at x = ox (both bedrooms alike).
void add_bedroom_furniture(World* w, const char* suffix, double ox) {
  const std::string s(suffix);
  w->obstacles.push_back(obstacle(("bed" + s).c_str(), 550, rect(ox, 3950, ox + 1900, 4900)));
  w->obstacles.push_back(obstacle(("nightstand" + s).c_str(), 600, rect(ox + 1950, 4450, ox + 2400, 4900)));
  w->obstacles.push_back(obstacle(("wardrobe" + s).c_str(), 2000, rect(ox + 2350, 3000, ox + 2850, 4000)));
}

}  // namespace

World builtin_home() {
  World w;
  w.name = "home";
  w.width_mm = 10000.0;
  w.height_mm = 5000.0;
  w.clutter_seed = 7;

  // Outer walls, 100 mm thick, inside the bounds.
  w.obstacles.push_back(obstacle("wall_south", kWallMm, rect(0, 0, 10000, 100)));
  w.obstacles.push_back(obstacle("wall_north", kWallMm, rect(0, 4900, 10000, 5000)));
  w.obstacles.push_back(obstacle("wall_west", kWallMm, rect(0, 100, 100, 4900)));
  w.obstacles.push_back(obstacle("wall_east", kWallMm, rect(9900, 100, 10000, 4900)));
  // The wall between the bedrooms/kitchen and the hall/living room (y 2750-2850)
  // with the bedroom doors (x 1100-1900, 4050-4850) and the kitchen opening (6800-8400).
  w.obstacles.push_back(obstacle("wall_mid_a", kWallMm, rect(100, 2750, 1100, 2850)));
  w.obstacles.push_back(obstacle("wall_mid_b", kWallMm, rect(1900, 2750, 4050, 2850)));
  w.obstacles.push_back(obstacle("wall_mid_c", kWallMm, rect(4850, 2750, 6800, 2850)));
  w.obstacles.push_back(obstacle("wall_mid_d", kWallMm, rect(8400, 2750, 9900, 2850)));
  w.obstacles.push_back(obstacle("wall_bedrooms", kWallMm, rect(2950, 2850, 3050, 4900)));
  w.obstacles.push_back(obstacle("wall_bed2_kitchen", kWallMm, rect(5900, 2850, 6000, 4900)));
  // Hall | living room, door y 900-2000.
  w.obstacles.push_back(obstacle("wall_hall_a", kWallMm, rect(2950, 100, 3050, 900)));
  w.obstacles.push_back(obstacle("wall_hall_b", kWallMm, rect(2950, 2000, 3050, 2750)));

  // Furniture.
  w.obstacles.push_back(obstacle("shoe_cabinet", 900, rect(1700, 100, 2700, 500)));
  w.obstacles.push_back(obstacle("bench", 450, rect(100, 1900, 500, 2600)));
  w.obstacles.push_back(obstacle("tv_stand", 500, rect(3900, 100, 5100, 450)));
  w.obstacles.push_back(obstacle("sofa", 800, rect(3700, 1500, 5300, 2150)));
  w.obstacles.push_back(obstacle("pouf", 250, rect(6350, 450, 6850, 950)));  // below the lasers
  w.obstacles.push_back(obstacle("dining_table", 750, rect(7300, 900, 8500, 1700)));
  w.obstacles.push_back(obstacle("shelves", 1800, rect(9550, 300, 9900, 2300)));
  w.obstacles.push_back(obstacle("counter", 900, rect(6000, 4300, 9200, 4900)));
  w.obstacles.push_back(obstacle("fridge", 1800, rect(9200, 4200, 9900, 4900)));
  add_bedroom_furniture(&w, "1", 100);
  add_bedroom_furniture(&w, "2", 3050);

  // Objects A-N: label, kind, x, y, base z, yaw (front = +x of the object), width,
  // depth, height (mm), features, appearance seed.
  w.objects = {
      object("A", kPanel, 110, 1100, 800, 0, 800, 20, 1000, 80, 101),     // hall: poster, west wall
      object("B", kPanel, 2200, 110, 1000, 90, 700, 20, 900, 70, 102),    // hall: picture over the cabinet
      object("C", kPanel, 2940, 2375, 1000, 180, 600, 20, 800, 60, 200),  // hall: poster (twin of J)
      object("D", kPanel, 4500, 250, 520, 90, 1100, 80, 650, 90, 104),    // living: TV on its stand
      object("E", kBox, 7900, 1300, 750, 45, 400, 400, 600, 70, 105),     // living: vase on the table
      object("F", kPanel, 9540, 1300, 900, 180, 1200, 20, 600, 85, 106),  // living: books on the shelves
      object("G", kPanel, 9100, 2740, 1100, -90, 900, 20, 700, 75, 107),  // living: painting, north wall
      object("H", kBox, 8600, 4550, 900, -90, 400, 350, 450, 70,
             108),  // kitchen: coffee machine on the counter
      object("I", kBox, 7000, 4550, 900, -90, 500, 350, 300, 55, 109),    // kitchen: microwave on the counter
      object("J", kPanel, 6010, 3800, 1000, 0, 600, 20, 800, 60, 200),    // kitchen: poster (twin of C)
      object("K", kPanel, 1000, 4890, 1000, -90, 900, 20, 600, 65, 111),  // bedroom1: poster over the bed
      object("L", kBox, 2275, 4675, 600, 0, 400, 400, 500, 70, 112),      // bedroom1: lamp on the nightstand
      object("M", kPanel, 3060, 3900, 1000, 0, 800, 20, 700, 70, 113),    // bedroom2: poster, west wall
      object("N", kBox, 5225, 4675, 600, 0, 400, 400, 500, 70, 114),      // bedroom2: lamp on the nightstand
  };

  // Nodes: where the mapper stood; the regions tile the house. Both bedroom
  // regions are 2950 x 2200 with their node at (1400, 600) from the corner.
  w.nodes = {
      node("bedroom1", 1400, 3400, 90, rect(0, 2800, 2950, 5000)),
      node("hall", 1500, 1500, 0, rect(0, 0, 3000, 2800)),
      node("living", 5900, 1300, 90, rect(3000, 0, 10000, 2800)),
      node("kitchen", 7800, 3400, 180, rect(5900, 2800, 10000, 5000)),
      node("bedroom2", 4350, 3400, 90, rect(2950, 2800, 5900, 5000)),
  };

  // The rendered camera's pictures (docs/world-format.md), one per object from the shared
  // textures folder. C and J have different labels, so they get different pictures.
  const char* const pictures[][2] = {
      {"A", "butterfly.jpg"},  {"B", "messi5.jpg"},       {"C", "fruits.jpg"},       {"D", "home.jpg"},
      {"E", "orange.jpg"},     {"F", "board.jpg"},        {"G", "ela_original.jpg"}, {"H", "smarties.png"},
      {"I", "cards.png"},      {"J", "squirrel_cls.jpg"}, {"K", "stuff.jpg"},        {"L", "apple.jpg"},
      {"M", "chicky_512.png"}, {"N", "basketball1.png"},
  };
  for (ObjectSpec& o : w.objects) {
    for (const auto& p : pictures) {
      if (o.label == p[0]) o.texture = p[1];
    }
  }

  w.lasers = {laser(hal::kRobotLaserMounts[0]), laser(hal::kRobotLaserMounts[1])};  // the robot's
  return w;
}

}  // namespace hybridloc::sim
