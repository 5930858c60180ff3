// `hybridloc-sim generate` (world_generator.h): apartments and offices that the world reader takes
// back unchanged, the same bytes for the same seed, look-alike rooms, twin objects, free node points
// and every room reachable on foot.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"
#include "hybridloc/sim/world_generator.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

const WorldKind kKinds[] = {WorldKind::kApartment, WorldKind::kOffice};
const std::uint64_t kSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};

World generated(WorldKind kind, std::uint64_t seed) {
  GeneratorOptions o;
  o.kind = kind;
  o.seed = seed;
  World w;
  std::string error;
  if (!generate_world(o, &w, &error)) FAIL(("generate_world failed: " + error).c_str());
  return w;
}

std::string what(const World& w) {
  return "world " + w.name;
}

double area_mm2(const Polygon& p) {
  double a = 0.0;
  const std::size_t n = p.vertices_mm.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& u = p.vertices_mm[i];
    const Vec2& v = p.vertices_mm[(i + 1) % n];
    a += u.x_mm * v.y_mm - v.x_mm * u.y_mm;
  }
  return std::fabs(a) / 2.0;
}

struct Box {
  double x0, y0, x1, y1;
};
Box bounds_of(const Polygon& p) {
  Box b{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Vec2& v : p.vertices_mm) {
    b.x0 = std::min(b.x0, v.x_mm);
    b.y0 = std::min(b.y0, v.y_mm);
    b.x1 = std::max(b.x1, v.x_mm);
    b.y1 = std::max(b.y1, v.y_mm);
  }
  return b;
}
// Footprint of an object (its yaw turns depth and width; generated yaws are multiples of 90°).
Box footprint_of(const ObjectSpec& o) {
  const double c = std::fabs(std::cos(o.yaw_rad)), s = std::fabs(std::sin(o.yaw_rad));
  const double hx = (c * o.depth_mm + s * o.width_mm) / 2, hy = (s * o.depth_mm + c * o.width_mm) / 2;
  return Box{o.x_mm - hx, o.y_mm - hy, o.x_mm + hx, o.y_mm + hy};
}
bool overlap(const Box& a, const Box& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// Pairs of node indices whose regions have the same area within 1 %.
std::vector<std::pair<int, int>> equal_area_pairs(const World& w) {
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t a = 0; a < w.nodes.size(); ++a) {
    for (std::size_t b = a + 1; b < w.nodes.size(); ++b) {
      const double aa = area_mm2(w.nodes[a].region), ab = area_mm2(w.nodes[b].region);
      if (std::fabs(aa - ab) <= 0.01 * std::max(aa, ab)) pairs.emplace_back(int(a), int(b));
    }
  }
  return pairs;
}

// Labels of the objects in each node's region.
std::vector<std::set<std::string>> labels_by_region(const Simulator& sim) {
  std::vector<std::set<std::string>> by(sim.world().nodes.size());
  for (const ObjectSpec& o : sim.world().objects) {
    const int r = sim.region_of(Vec2{o.x_mm, o.y_mm});
    if (r >= 0) by[static_cast<std::size_t>(r)].insert(o.label);
  }
  return by;
}

// Node points that a robot with clearance_mm around it can reach from node 0 (flood fill on a
// 100 mm grid of free cell centres).
std::vector<bool> reachable_nodes(const Simulator& sim, double clearance_mm) {
  const World& w = sim.world();
  constexpr double kCellMm = 100.0;
  const int nx = static_cast<int>(w.width_mm / kCellMm), ny = static_cast<int>(w.height_mm / kCellMm);
  auto cell_of = [&](double x, double y) {
    return std::min(ny - 1, static_cast<int>(y / kCellMm)) * nx +
           std::min(nx - 1, static_cast<int>(x / kCellMm));
  };
  std::vector<char> state(static_cast<std::size_t>(nx * ny), 0);  // 0 unknown, 1 reached, 2 blocked
  auto free_cell = [&](int c) {
    return sim.is_free(Vec2{(c % nx + 0.5) * kCellMm, (c / nx + 0.5) * kCellMm}, clearance_mm);
  };
  std::deque<int> todo{cell_of(w.nodes[0].pose.x_mm, w.nodes[0].pose.y_mm)};
  state[static_cast<std::size_t>(todo.front())] = 1;
  while (!todo.empty()) {
    const int c = todo.front();
    todo.pop_front();
    const int cx = c % nx, cy = c / nx;
    const int next[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= nx || n[1] >= ny) continue;
      const int k = n[1] * nx + n[0];
      if (state[static_cast<std::size_t>(k)] != 0) continue;
      state[static_cast<std::size_t>(k)] = free_cell(k) ? 1 : 2;
      if (state[static_cast<std::size_t>(k)] == 1) todo.push_back(k);
    }
  }
  std::vector<bool> reached;
  for (const NodeSpec& n : w.nodes)
    reached.push_back(state[static_cast<std::size_t>(cell_of(n.pose.x_mm, n.pose.y_mm))] == 1);
  return reached;
}

}  // namespace

TEST_GROUP(WorldGenerator){};

TEST(WorldGenerator, GeneratedWorldsReadBackUnchangedThroughTheWorldReader) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const World w = generated(kind, seed);
      const std::string text = format_world(w);
      World back;
      std::string error;
      CHECK_TRUE_TEXT(parse_world(text, "gen.world", &back, &error), (what(w) + ": " + error).c_str());
      STRCMP_EQUAL(text.c_str(), format_world(back).c_str());
      LONGS_EQUAL(2, back.lasers.size());
      CHECK(back.nodes.size() <= algo::kMaxNodes);
    }
  }
}

TEST(WorldGenerator, TheSameSeedWritesTheSameBytesAndOtherSeedsOtherWorlds) {
  for (WorldKind kind : kKinds) {
    std::set<std::string> texts;
    for (std::uint64_t seed : kSeeds) {
      const std::string a = format_world(generated(kind, seed));
      STRCMP_EQUAL(a.c_str(), format_world(generated(kind, seed)).c_str());
      texts.insert(a);
    }
    LONGS_EQUAL(sizeof kSeeds / sizeof kSeeds[0], texts.size());
  }
  CHECK(format_world(generated(WorldKind::kApartment, 1)) != format_world(generated(WorldKind::kOffice, 1)));
}

TEST(WorldGenerator, ApartmentsHaveFourToSevenRoomsAndOfficesFourToEightOffices) {
  for (std::uint64_t seed : kSeeds) {
    const World a = generated(WorldKind::kApartment, seed);
    CHECK_TEXT(a.nodes.size() >= 4 && a.nodes.size() <= 7, what(a).c_str());
    CHECK_TEXT(a.width_mm >= 5000 && a.width_mm <= 15000 && a.height_mm >= 5000 && a.height_mm <= 12000,
               what(a).c_str());
    const World o = generated(WorldKind::kOffice, seed);
    int offices = 0;
    for (const NodeSpec& n : o.nodes) offices += n.name.rfind("office", 0) == 0 ? 1 : 0;
    CHECK_TEXT(offices >= 4 && offices <= 8, what(o).c_str());
    LONGS_EQUAL_TEXT(offices + 3, o.nodes.size(), what(o).c_str());  // + corridor, meeting room, kitchen
  }
}

TEST(WorldGenerator, EveryWorldHasLookAlikeRoomsThatAnObjectTellsApart) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const Simulator sim(generated(kind, seed));
      const std::vector<std::pair<int, int>> pairs = equal_area_pairs(sim.world());
      CHECK_TEXT(!pairs.empty(), (what(sim.world()) + ": no two regions of equal area").c_str());
      const std::vector<std::set<std::string>> labels = labels_by_region(sim);
      for (const auto& [a, b] : pairs) {
        const std::set<std::string>& la = labels[static_cast<std::size_t>(a)];
        const std::set<std::string>& lb = labels[static_cast<std::size_t>(b)];
        CHECK_TEXT(la != lb, (what(sim.world()) + ": rooms " + sim.world().nodes[a].name + " and " +
                              sim.world().nodes[b].name + " have the same objects")
                                 .c_str());
      }
    }
  }
}

TEST(WorldGenerator, TwinObjectsShareOneModelInTwoDifferentRooms) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const Simulator sim(generated(kind, seed));
      const World& w = sim.world();
      int twins = 0;
      for (std::size_t a = 0; a < w.objects.size(); ++a) {
        for (std::size_t b = a + 1; b < w.objects.size(); ++b) {
          const ObjectSpec& p = w.objects[a];
          const ObjectSpec& q = w.objects[b];
          if (p.label != q.label) continue;
          CHECK(p.appearance_seed == q.appearance_seed && p.texture == q.texture && !p.texture.empty());
          if (sim.region_of(Vec2{p.x_mm, p.y_mm}) != sim.region_of(Vec2{q.x_mm, q.y_mm})) ++twins;
        }
      }
      CHECK_TEXT(twins >= 1, (what(w) + ": no twin objects in two rooms").c_str());
    }
  }
}

TEST(WorldGenerator, EveryNodeStandsFreeInItsOwnRegion) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const Simulator sim(generated(kind, seed));
      for (std::size_t i = 0; i < sim.world().nodes.size(); ++i) {
        const NodeSpec& n = sim.world().nodes[i];
        const std::string where = what(sim.world()) + ", node " + n.name;
        LONGS_EQUAL_TEXT(static_cast<long>(i), sim.region_of(Vec2{n.pose.x_mm, n.pose.y_mm}), where.c_str());
        CHECK_TEXT(sim.is_free(Vec2{n.pose.x_mm, n.pose.y_mm}, 400.0), where.c_str());
      }
    }
  }
}

TEST(WorldGenerator, EveryRoomCanBeWalkedToThroughTheDoors) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const Simulator sim(generated(kind, seed));
      const std::vector<bool> reached = reachable_nodes(sim, 250.0);
      for (std::size_t i = 0; i < reached.size(); ++i) {
        CHECK_TEXT(reached[i], (what(sim.world()) + ": cannot reach " + sim.world().nodes[i].name).c_str());
      }
    }
  }
}

TEST(WorldGenerator, ObjectsStayInsideTheFootprintAndOutOfTheWalls) {
  for (WorldKind kind : kKinds) {
    for (std::uint64_t seed : kSeeds) {
      const World w = generated(kind, seed);
      for (const ObjectSpec& o : w.objects) {
        const Box f = footprint_of(o);
        const std::string where = what(w) + ", object " + o.label;
        CHECK_TEXT(f.x0 >= 0 && f.y0 >= 0 && f.x1 <= w.width_mm && f.y1 <= w.height_mm, where.c_str());
        for (const Obstacle& ob : w.obstacles) {
          if (ob.name.rfind("wall", 0) != 0) continue;
          CHECK_TEXT(!overlap(f, bounds_of(ob.shape)), (where + " in " + ob.name).c_str());
        }
      }
      for (const Obstacle& ob : w.obstacles) {
        const Box b = bounds_of(ob.shape);
        CHECK_TEXT(b.x0 >= 0 && b.y0 >= 0 && b.x1 <= w.width_mm && b.y1 <= w.height_mm, ob.name.c_str());
      }
    }
  }
}

TEST(WorldGenerator, PeopleStandInFreeFloorAwayFromTheNodes) {
  for (WorldKind kind : kKinds) {
    const World w = generated(kind, 1);
    LONGS_EQUAL(2, w.people.size());
    World empty_world = w;
    empty_world.people.clear();
    const Simulator sim(empty_world);
    for (const PersonSpec& p : w.people) {
      CHECK(sim.is_free(Vec2{p.x_mm, p.y_mm}, p.radius_mm + 300.0));
      for (const NodeSpec& n : w.nodes)
        CHECK(std::hypot(n.pose.x_mm - p.x_mm, n.pose.y_mm - p.y_mm) >= 900.0);
    }
  }
  GeneratorOptions none;
  none.people = 0;
  World w;
  std::string error;
  CHECK_TRUE(generate_world(none, &w, &error));
  LONGS_EQUAL(0, w.people.size());
}

TEST(WorldGenerator, TheMapOfAGeneratedWorldHasLandmarksAtEveryNode) {
  for (WorldKind kind : kKinds) {
    const Simulator sim(generated(kind, 1));
    static algo::Map map;  // large: static storage
    MapBuildReport report;
    const Status s = build_map(sim, MapBuildOptions{}, &map, &report);
    CHECK_TEXT(s == Status::kOk, (what(sim.world()) + ": " + report.failure).c_str());
    for (const MapBuildReport::NodeEntry& n : report.nodes) {
      CHECK_TEXT(n.objects.size() >= 2, (what(sim.world()) + ", node " + n.name).c_str());
    }
  }
}

TEST(WorldGenerator, KindNamesParseBack) {
  WorldKind k = WorldKind::kApartment;
  CHECK_TRUE(parse_world_kind("office", &k));
  CHECK(k == WorldKind::kOffice);
  STRCMP_EQUAL("office", world_kind_name(k));
  CHECK_TRUE(parse_world_kind("apartment", &k));
  STRCMP_EQUAL("apartment", world_kind_name(k));
  CHECK_FALSE(parse_world_kind("castle", &k));
}
