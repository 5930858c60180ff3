// The map builder on the home: every node gets landmarks measured in its own
// frame, arcs join the right nodes with their matched relative poses, the same seed gives the same map,
// and errors from the map come back unchanged.
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

algo::Map g_map;  // megabytes: static storage
algo::Map g_other;
const Simulator g_home(builtin_home());

int node_index(const World& w, const std::string& name) {
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    if (w.nodes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool has_edge(const algo::Map& m, int a, int b) {
  for (const algo::MapEdge& e : m.edges()) {
    if ((e.from == a && e.to == b) || (e.from == b && e.to == a)) return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(MapBuilder){void setup() override{g_map.clear();
}
}
;

TEST(MapBuilder, EveryHomeNodeGetsSeveralLandmarks) {
  MapBuildReport report;
  CHECK(build_map(g_home, MapBuildOptions{}, &g_map, &report) == Status::kOk);
  CHECK_TRUE(g_map.finalized());
  const World& w = g_home.world();
  LONGS_EQUAL(5, g_map.node_count());
  LONGS_EQUAL(5, report.nodes.size());
  std::map<std::string, int> nodes_with;
  for (std::size_t n = 0; n < w.nodes.size(); ++n) {
    const algo::MapNode& node = g_map.node(n);
    STRCMP_EQUAL(w.nodes[n].name.c_str(), node.name.text);
    STRCMP_EQUAL(w.nodes[n].name.c_str(), report.nodes[n].name.c_str());
    CHECK(node.objects.size() >= 3 && node.objects.size() <= 7);
    LONGS_EQUAL(node.objects.size(), report.nodes[n].objects.size());
    LONGS_EQUAL(node.scan_mm.size(), report.nodes[n].scan_points);
    CHECK(node.scan_mm.size() > 700);
    for (std::size_t k = 0; k < node.objects.size(); ++k) {
      const algo::MapObject& o = g_map.object(node.objects[k]);
      LONGS_EQUAL(n, o.node);
      CHECK(o.feature_count > 10);
      STRCMP_EQUAL(report.nodes[n].objects[k].c_str(), o.label.text);
      LONGS_EQUAL(report.nodes[n].object_feature_counts[k], o.feature_count);
      ++nodes_with[o.label.text];
    }
  }
  int shared = 0;
  for (const auto& entry : nodes_with) shared += entry.second >= 2 ? 1 : 0;
  CHECK(shared >= 8);  // most of the 14 objects are landmarks of two nodes or more
}

TEST(MapBuilder, LandmarkFeaturesAreTrueObjectPointsInTheNodeFrame) {
  World quiet = g_home.world();
  quiet.camera.pixel_noise_px = 0.0;
  quiet.camera.disparity_noise_px = 0.0;
  const Simulator sim(quiet);
  CHECK(build_map(sim, MapBuildOptions{}, &g_map) == Status::kOk);
  for (std::size_t i = 0; i < g_map.object_count(); ++i) {
    const algo::MapObject& o = g_map.object(i);
    const algo::Pose2 node = quiet.nodes[o.node].pose;
    std::size_t truth_object = quiet.objects.size();
    for (std::size_t k = 0; k < quiet.objects.size(); ++k) {
      if (quiet.objects[k].label == o.label.text) truth_object = k;
    }
    CHECK(truth_object < quiet.objects.size());
    std::set<int> used;
    for (const algo::Feature& f : g_map.features_of(i)) {
      // The nearest true feature of the object, expressed in the node frame.
      double best = INFINITY;
      int best_k = -1;
      for (int k = 0; k < quiet.objects[truth_object].feature_count; ++k) {
        double pw[3];
        sim.object_feature(truth_object, k, pw, nullptr);
        const double c = std::cos(node.theta_rad), s = std::sin(node.theta_rad);
        const double dx = pw[0] - node.x_mm, dy = pw[1] - node.y_mm;
        const double d = std::hypot(
            std::hypot(c * dx + s * dy - f.position_mm.x_mm, -s * dx + c * dy - f.position_mm.y_mm),
            pw[2] - f.position_mm.z_mm);
        if (d < best) {
          best = d;
          best_k = k;
        }
      }
      CHECK(best < 0.05);
      CHECK(used.insert(best_k).second);  // each surface feature enters a model once
    }
  }
}

TEST(MapBuilder, ArcsJoinConsecutiveTouchingAndOpenNodesWithTheirMatchedPose) {
  CHECK(build_map(g_home, MapBuildOptions{}, &g_map) == Status::kOk);
  const World& w = g_home.world();
  // The arcs' poses come from scan matching (test_map_from_recording.cpp): within 45 mm and 0.8 deg
  // of the truth on the home (measured worst 34.3 mm, 0.62 deg).
  for (const algo::MapEdge& e : g_map.edges()) {
    const algo::Pose2 truth = algo::compose(algo::inverse(w.nodes[e.from].pose), w.nodes[e.to].pose);
    CHECK(std::hypot(truth.x_mm - e.to_in_from.x_mm, truth.y_mm - e.to_in_from.y_mm) < 45.0);
    CHECK(std::fabs(algo::wrap_angle_rad(truth.theta_rad - e.to_in_from.theta_rad)) < algo::deg_to_rad(0.8));
  }
  const int b1 = node_index(w, "bedroom1"), hall = node_index(w, "hall"), living = node_index(w, "living");
  const int kitchen = node_index(w, "kitchen"), b2 = node_index(w, "bedroom2");
  CHECK_TRUE(has_edge(g_map, b1, hall));
  CHECK_TRUE(has_edge(g_map, hall, living));
  CHECK_TRUE(has_edge(g_map, living, kitchen));
  CHECK_TRUE(has_edge(g_map, living, b2));
  CHECK_TRUE(has_edge(g_map, kitchen, b2));
  CHECK_TRUE(has_edge(g_map, b1, b2));
  // Their drawn regions meet over 50 mm only, inside a wall, but the places computed from their
  // scans share a free boundary (node_regions.h).
  CHECK_TRUE(has_edge(g_map, hall, b2));
  CHECK_FALSE(has_edge(g_map, b1, living));  // corner contact only
  CHECK_FALSE(has_edge(g_map, hall, kitchen));
  LONGS_EQUAL(7, g_map.edges().size());
  algo::Pose2 p;
  CHECK(g_map.relative_pose(static_cast<std::uint16_t>(b1), static_cast<std::uint16_t>(kitchen), &p) ==
        Status::kOk);
  const algo::Pose2 truth = algo::compose(algo::inverse(w.nodes[b1].pose), w.nodes[kitchen].pose);
  CHECK(std::hypot(truth.x_mm - p.x_mm, truth.y_mm - p.y_mm) < 90.0);  // two arcs
}

TEST(MapBuilder, SameSeedSameMapOtherSeedOtherMeasurements) {
  MapBuildOptions options;
  options.seed = 17;
  CHECK(build_map(g_home, options, &g_map) == Status::kOk);
  CHECK(build_map(g_home, options, &g_other) == Status::kOk);
  LONGS_EQUAL(g_map.features().size(), g_other.features().size());
  for (std::size_t i = 0; i < g_map.features().size(); ++i) {
    CHECK_EQUAL(g_map.features()[i].position_mm.x_mm, g_other.features()[i].position_mm.x_mm);
    CHECK_EQUAL(g_map.features()[i].descriptor.v[5], g_other.features()[i].descriptor.v[5]);
  }
  options.seed = 18;
  CHECK(build_map(g_home, options, &g_other) == Status::kOk);
  bool differs = g_map.features().size() != g_other.features().size();
  for (std::size_t i = 0; !differs && i < g_map.features().size(); ++i) {
    differs = g_map.features()[i].position_mm.x_mm != g_other.features()[i].position_mm.x_mm;
  }
  CHECK_TRUE(differs);
}

TEST(MapBuilder, LandmarkThresholdIsHonoured) {
  MapBuildOptions options;
  options.landmark_min_features = 1000;
  MapBuildReport report;
  CHECK(build_map(g_home, options, &g_map, &report) == Status::kOk);
  LONGS_EQUAL(0, g_map.object_count());
  LONGS_EQUAL(5, g_map.node_count());
  for (const MapBuildReport::NodeEntry& n : report.nodes) CHECK_TRUE(n.objects.empty());
}

TEST(MapBuilder, ErrorsFromTheMapComeBack) {
  CHECK(build_map(g_home, MapBuildOptions{}, nullptr) == Status::kInvalidArgument);
  World w = g_home.world();
  w.nodes[1].name = "a_name_too_long_for_a_label";
  CHECK(build_map(Simulator(w), MapBuildOptions{}, &g_map) == Status::kCapacityExceeded);
  w.nodes.clear();
  CHECK(build_map(Simulator(w), MapBuildOptions{}, &g_map) == Status::kNoNodes);
  // A node where the lasers see nothing has no layout: the map refuses it.
  World empty = g_home.world();
  empty.obstacles.clear();
  CHECK(build_map(Simulator(empty), MapBuildOptions{}, &g_map) == Status::kEmptyInput);
}
