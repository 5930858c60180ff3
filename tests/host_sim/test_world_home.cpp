// The built-in home: five nodes whose regions tile the free space, objects A-N
// with one pair of identical twins, two bedrooms whose layouts are alike, and
// enough objects in view everywhere for localization.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

// Built before the tests run (static storage, outside the leak checker's view).
const Simulator g_home(builtin_home());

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

int node_index(const World& w, const std::string& name) {
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    if (w.nodes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// Fraction of the points of scan a (node frame) that have a point of scan b
// within tol_mm: 1 when the two places look the same to the lasers.
double scan_agreement(const std::vector<algo::Point2>& a, const std::vector<algo::Point2>& b, double tol_mm) {
  if (a.empty()) return 0.0;
  int close = 0;
  for (const algo::Point2& p : a) {
    for (const algo::Point2& q : b) {
      if (std::hypot(p.x_mm - q.x_mm, p.y_mm - q.y_mm) < tol_mm) {
        ++close;
        break;
      }
    }
  }
  return static_cast<double>(close) / static_cast<double>(a.size());
}

}  // namespace

TEST_GROUP(HomeWorld){};

TEST(HomeWorld, HasFiveNodesFourteenObjectsAToNAndTwoLasers) {
  const World& w = g_home.world();
  STRCMP_EQUAL("home", w.name.c_str());
  DOUBLES_EQUAL(10000.0, w.width_mm, 0.0);
  DOUBLES_EQUAL(5000.0, w.height_mm, 0.0);
  LONGS_EQUAL(5, w.nodes.size());
  LONGS_EQUAL(14, w.objects.size());
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    STRCMP_EQUAL(std::string(1, static_cast<char>('A' + i)).c_str(), w.objects[i].label.c_str());
    CHECK(w.objects[i].feature_count >= 40 && w.objects[i].feature_count <= 90);
    CHECK(std::max(w.objects[i].width_mm, w.objects[i].height_mm) >= 300.0);
    CHECK(std::max(w.objects[i].width_mm, w.objects[i].height_mm) <= 1200.0);
  }
  LONGS_EQUAL(2, w.lasers.size());
  DOUBLES_EQUAL(150.0, w.lasers[0].mount.x_mm, 0.0);
  DOUBLES_EQUAL(-150.0, w.lasers[1].mount.x_mm, 0.0);
  DOUBLES_EQUAL(algo::kPi, w.lasers[1].mount.theta_rad, 1e-12);
}

TEST(HomeWorld, TwinObjectsHaveIdenticalDescriptorsAndDistinctLabelsAndPlaces) {
  const World& w = g_home.world();
  int pairs = 0;
  for (std::size_t a = 0; a < w.objects.size(); ++a) {
    for (std::size_t b = a + 1; b < w.objects.size(); ++b) {
      if (w.objects[a].appearance_seed != w.objects[b].appearance_seed) continue;
      ++pairs;
      CHECK(w.objects[a].label != w.objects[b].label);
      CHECK(std::hypot(w.objects[a].x_mm - w.objects[b].x_mm, w.objects[a].y_mm - w.objects[b].y_mm) >
            1000.0);
      for (int k = 0; k < w.objects[a].feature_count; ++k) {
        const algo::Descriptor da = g_home.object_descriptor(a, k), db = g_home.object_descriptor(b, k);
        for (std::size_t j = 0; j < algo::kDescriptorDim; ++j) CHECK_EQUAL(da.v[j], db.v[j]);
      }
    }
  }
  LONGS_EQUAL(1, pairs);
}

TEST(HomeWorld, RegionsPartitionTheFreeSpace) {
  const World& w = g_home.world();
  algo::Rng rng(5);
  int free_points = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec2 p{rng.uniform(0, w.width_mm), rng.uniform(0, w.height_mm)};
    if (!g_home.is_free(p, 0.0)) continue;
    ++free_points;
    int containing = 0;
    for (const NodeSpec& n : w.nodes) containing += n.region.contains(p) ? 1 : 0;
    if (containing != 1) {
      FAIL(("free point (" + std::to_string(p.x_mm) + ", " + std::to_string(p.y_mm) + ") is in " +
            std::to_string(containing) + " regions")
               .c_str());
    }
    CHECK(g_home.region_of(p) >= 0);
  }
  CHECK(free_points > 10000);  // most of the house is free floor
  // Points exactly on a shared region edge still belong to exactly one region.
  const Vec2 on_edge{3000.0, 1500.0};
  LONGS_EQUAL(node_index(w, "living"), g_home.region_of(on_edge));
}

TEST(HomeWorld, EveryNodeStandsFreeInItsOwnRegion) {
  const World& w = g_home.world();
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    const Vec2 p{w.nodes[i].pose.x_mm, w.nodes[i].pose.y_mm};
    LONGS_EQUAL(static_cast<long>(i), g_home.region_of(p));
    CHECK_TRUE(g_home.is_free(p, 400.0));
  }
}

TEST(HomeWorld, TheTwoBedroomsHaveAlikeLayouts) {
  const World& w = g_home.world();
  const int b1 = node_index(w, "bedroom1"), b2 = node_index(w, "bedroom2");
  CHECK(b1 >= 0 && b2 >= 0);
  const NodeSpec& n1 = w.nodes[static_cast<std::size_t>(b1)];
  const NodeSpec& n2 = w.nodes[static_cast<std::size_t>(b2)];
  const Box r1 = bounds_of(n1.region), r2 = bounds_of(n2.region);
  DOUBLES_EQUAL(r1.x1 - r1.x0, r2.x1 - r2.x0, 1e-9);
  DOUBLES_EQUAL(r1.y1 - r1.y0, r2.y1 - r2.y0, 1e-9);
  DOUBLES_EQUAL(n1.pose.x_mm - r1.x0, n2.pose.x_mm - r2.x0, 1e-9);
  DOUBLES_EQUAL(n1.pose.y_mm - r1.y0, n2.pose.y_mm - r2.y0, 1e-9);
  DOUBLES_EQUAL(n1.pose.theta_rad, n2.pose.theta_rad, 1e-12);

  // What the lasers see from the two node points agrees almost everywhere
  // (all but what is seen through the doors); no other node looks like them.
  World quiet = w;
  for (LaserSpec& l : quiet.lasers) {
    l.noise_sigma_mm = 0.0;
    l.spurious_rate = 0.0;
  }
  const Simulator sim(quiet);
  algo::Rng rng(1);
  const std::vector<algo::Point2> s1 = sim.scan(n1.pose, rng);
  CHECK(scan_agreement(s1, sim.scan(n2.pose, rng), 30.0) > 0.75);
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    if (static_cast<int>(i) == b1 || static_cast<int>(i) == b2) continue;
    CHECK(scan_agreement(s1, sim.scan(w.nodes[i].pose, rng), 30.0) < 0.1);
  }
}

TEST(HomeWorld, IsFreeAndRegionOfAnswerForWallsBoundsAndPeople) {
  Simulator sim(builtin_home());
  const Vec2 open_floor{1500.0, 1500.0};
  CHECK_TRUE(sim.is_free(open_floor, 300.0));
  CHECK_FALSE(sim.is_free(Vec2{50.0, 1500.0}, 0.0));     // inside the west wall
  CHECK_FALSE(sim.is_free(Vec2{300.0, 1500.0}, 250.0));  // disc reaches the west wall (face at x = 100)
  CHECK_TRUE(sim.is_free(Vec2{300.0, 1500.0}, 150.0));
  CHECK_FALSE(sim.is_free(Vec2{-10.0, 1500.0}, 0.0));   // out of bounds
  CHECK_FALSE(sim.is_free(Vec2{5000.0, 1800.0}, 0.0));  // on the sofa
  CHECK_FALSE(sim.is_free(Vec2{6600.0, 700.0}, 0.0));   // the low pouf still blocks the robot
  CHECK_FALSE(sim.is_free(Vec2{NAN, 1.0}, 0.0));
  LONGS_EQUAL(-1, sim.region_of(Vec2{-10.0, 1500.0}));
  LONGS_EQUAL(-1, sim.region_of(Vec2{10500.0, 1500.0}));
  sim.set_people({PersonSpec{1500.0, 1900.0, 200.0, 1750.0}});
  CHECK_FALSE(sim.is_free(open_floor, 300.0));  // person 400 mm away, radius 200
  CHECK_TRUE(sim.is_free(open_floor, 150.0));
  sim.set_people({});
  CHECK_TRUE(sim.is_free(open_floor, 300.0));
}

TEST(HomeWorld, RandomFreePositionsSeeAtLeastTwoObjects) {
  const World& w = g_home.world();
  algo::Rng rng(11);
  int positions = 0, enough = 0;
  while (positions < 200) {
    const Vec2 p{rng.uniform(0, w.width_mm), rng.uniform(0, w.height_mm)};
    if (!g_home.is_free(p, 300.0)) continue;
    ++positions;
    std::vector<FeatureTruth> truth;
    (void)g_home.observe_features(algo::Pose2{p.x_mm, p.y_mm, rng.uniform(-algo::kPi, algo::kPi)}, rng,
                                  &truth);
    std::map<int, int> per_object;
    for (const FeatureTruth& t : truth) {
      if (t.object >= 0) ++per_object[t.object];
    }
    int landmarks = 0;
    for (const auto& entry : per_object) landmarks += entry.second > 10 ? 1 : 0;
    enough += landmarks >= 2 ? 1 : 0;
  }
  CHECK(enough >= 190);  // measured: all 1000 of 1000 probe positions
}
