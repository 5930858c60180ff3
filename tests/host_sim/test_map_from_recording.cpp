// Maps built from the mapper's recording alone, scored against the world's truth: arcs and node poses
// from scan matching (against what odometry alone gives), drawn and computed node regions against the
// rooms, and a recording written to a file and read back gives the same map.
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/mapping/recording_file.h"
#include "hybridloc/mapping/recording_map.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world_generator.h"
#include "support/map_compare.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;
using namespace hybridloc::sim;

namespace {

algo::Map g_map;  // megabytes: static storage
algo::Map g_other;

struct PoseErrors {
  double worst_mm = 0.0, worst_deg = 0.0;
  void add(const algo::Pose2& truth, const algo::Pose2& got) {
    worst_mm = std::max(worst_mm, std::hypot(truth.x_mm - got.x_mm, truth.y_mm - got.y_mm));
    worst_deg = std::max(worst_deg,
                         algo::rad_to_deg(std::fabs(algo::wrap_angle_rad(truth.theta_rad - got.theta_rad))));
  }
};

PoseErrors arc_errors(const World& w, const algo::Map& m) {
  PoseErrors e;
  for (const algo::MapEdge& a : m.edges()) {
    e.add(algo::compose(algo::inverse(w.nodes[a.from].pose), w.nodes[a.to].pose), a.to_in_from);
  }
  return e;
}

// The same arcs by the recording's odometry alone.
PoseErrors odometry_arc_errors(const World& w, const algo::Map& m, const Recording& rec) {
  PoseErrors e;
  for (const algo::MapEdge& a : m.edges()) {
    const algo::Pose2 odo = algo::compose(algo::inverse(rec.scans[rec.nodes[a.from].scan].odometry),
                                          rec.scans[rec.nodes[a.to].scan].odometry);
    e.add(algo::compose(algo::inverse(w.nodes[a.from].pose), w.nodes[a.to].pose), odo);
  }
  return e;
}

// Over free places of the world (300 mm clear, on a 200 mm grid, inside a room): the share whose
// node region in the map (put in the world by the node's true pose) is the room's, and the share in
// no node region of the map.
void region_agreement(const Simulator& sim, const algo::Map& m, double* agree, double* none) {
  const World& w = sim.world();
  int total = 0, same = 0, nowhere = 0;
  for (double y = 100.0; y < w.height_mm; y += 200.0) {
    for (double x = 100.0; x < w.width_mm; x += 200.0) {
      const Vec2 p{x, y};
      const int room = sim.region_of(p);
      if (room < 0 || !sim.is_free(p, 300.0)) continue;
      ++total;
      int holder = -1;
      for (std::size_t j = 0; j < m.node_count() && holder < 0; ++j) {
        const algo::MapNode& nd = m.node(j);
        const algo::Point2 q = algo::transform(algo::inverse(w.nodes[j].pose),
                                               algo::Point2{static_cast<float>(x), static_cast<float>(y)});
        if (algo::polygon_contains(nd.region_mm.data(), nd.region_mm.size(), q)) holder = static_cast<int>(j);
      }
      same += holder == room ? 1 : 0;
      nowhere += holder < 0 ? 1 : 0;
    }
  }
  *agree = total > 0 ? static_cast<double>(same) / total : 0.0;
  *none = total > 0 ? static_cast<double>(nowhere) / total : 0.0;
}

World generated(WorldKind kind, std::uint64_t seed) {
  GeneratorOptions g;
  g.kind = kind;
  g.seed = seed;
  World w;
  std::string error;
  CHECK_TEXT(generate_world(g, &w, &error), error.c_str());
  return w;
}

}  // namespace

TEST_GROUP(MapFromRecording){};

TEST(MapFromRecording, HomeArcsComeFromScanMatchingWithinCentimetresOfTheTruth) {
  const Simulator home(builtin_home());
  MapBuildReport report;
  Recording rec;
  CHECK(build_map(home, MapBuildOptions{}, &g_map, &report, &rec) == Status::kOk);
  // 31 scans along a 15 m walk (the home needs no station), every step matched; node scans matched to
  // walk scans near them.
  LONGS_EQUAL(31, report.scans);
  LONGS_EQUAL(30, report.steps_matched);
  LONGS_EQUAL(0, report.steps_odometry);
  CHECK(report.closures >= 5);
  LONGS_EQUAL(0, report.computed_regions);
  const PoseErrors matched = arc_errors(home.world(), g_map);
  const PoseErrors odometry = odometry_arc_errors(home.world(), g_map, rec);
  // Measured: worst arc 19.4 mm / 0.11 deg (the shortest chain of links: 34.3 mm / 0.62 deg); odometry
  // alone more than 10 times worse.
  CHECK_TEXT(matched.worst_mm < 45.0, std::to_string(matched.worst_mm).c_str());
  CHECK_TEXT(matched.worst_deg < 0.8, std::to_string(matched.worst_deg).c_str());
  CHECK_TEXT(odometry.worst_mm > 4.0 * matched.worst_mm, std::to_string(odometry.worst_mm).c_str());
  // Node poses in the map frame: the first node where the mapper put it, the others by matching.
  PoseErrors poses;
  for (std::size_t i = 0; i < g_map.node_count(); ++i)
    poses.add(home.world().nodes[i].pose, g_map.node(i).pose_in_map);
  CHECK_TEXT(poses.worst_mm < 45.0, std::to_string(poses.worst_mm).c_str());
  DOUBLES_EQUAL(home.world().nodes[0].pose.x_mm, g_map.node(0).pose_in_map.x_mm, 1e-9);
}

TEST(MapFromRecording, GeneratedWorldsArcsStayWithinTheirMeasuredError) {
  // Measured with the pose graph: apartment 1 worst arc 14.2 mm / 0.19 deg, office 1 52.6 mm / 0.26 deg
  // (with the shortest chain of links: 30.0 mm / 0.45 deg and 43.6 mm / 1.18 deg; the office's node poses
  // are 17.6 mm off at most, 57.3 before: its worst arc is 0.26 deg over a long arc). Office 1's 17.6 m
  // corridor, where matching slides along the walls: 148.9 mm before the corridor's stations added
  // scans along it.
  struct Case {
    WorldKind kind;
    double mm, deg;
  } cases[] = {{WorldKind::kApartment, 40.0, 0.6}, {WorldKind::kOffice, 60.0, 1.5}};
  for (const Case& c : cases) {
    const World w = generated(c.kind, 1);
    const Simulator sim(w);
    MapBuildReport report;
    CHECK(build_map(sim, MapBuildOptions{}, &g_map, &report) == Status::kOk);
    LONGS_EQUAL(0, report.steps_odometry);
    const PoseErrors e = arc_errors(w, g_map);
    CHECK_TEXT(e.worst_mm < c.mm, (w.name + " " + std::to_string(e.worst_mm)).c_str());
    CHECK_TEXT(e.worst_deg < c.deg, (w.name + " " + std::to_string(e.worst_deg)).c_str());
    double agree = 0.0, none = 0.0;
    region_agreement(sim, g_map, &agree, &none);
    CHECK_TEXT(agree > 0.995, std::to_string(agree).c_str());  // drawn regions, placed by matched poses
  }
}

TEST(MapFromRecording, ComputedRegionsFollowTheRoomsWhereNoneIsDrawn) {
  const Simulator home(builtin_home());
  MapBuildOptions options;
  options.draw_regions = false;
  MapBuildReport report;
  CHECK(build_map(home, options, &g_map, &report) == Status::kOk);
  LONGS_EQUAL(5, report.computed_regions);
  double agree = 0.0, none = 0.0;
  region_agreement(home, g_map, &agree, &none);
  // Measured: 83.8 % of the free places in their room's node region, 0.3 % in none.
  CHECK_TEXT(agree > 0.80, std::to_string(agree).c_str());
  CHECK_TEXT(none < 0.01, std::to_string(none).c_str());
  // Each node point lies in its own region.
  for (std::size_t i = 0; i < g_map.node_count(); ++i) {
    const algo::MapNode& n = g_map.node(i);
    CHECK_TRUE(algo::polygon_contains(n.region_mm.data(), n.region_mm.size(), algo::Point2{0.0f, 0.0f}));
  }
}

namespace {

// Labels of the objects the map keeps at the node named `name`.
std::vector<std::string> labels_at(const algo::Map& m, const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < m.node_count(); ++i) {
    if (name != m.node(i).name.text) continue;
    for (std::uint16_t o : m.node(i).objects) out.push_back(m.object(o).label.text);
  }
  return out;
}

bool holds(const std::vector<std::string>& labels, const char* label) {
  for (const std::string& l : labels) {
    if (l == label) return true;
  }
  return false;
}

}  // namespace

TEST(MapFromRecording, StationsBringTheEndsOfALongCorridorIntoItsObjects) {
  // Office seed 1: a 17.6 m corridor mapped from its middle; the posters on its end walls are 8.7 m
  // from the node point, beyond the camera's 6 m. Half the camera's range is the stations' reach.
  const World w = generated(WorldKind::kOffice, 1);
  const Simulator sim(w);
  Recording rec;
  MapperWalkReport walk;
  CHECK(record_mapping(sim, MapperWalkOptions{}, &rec, &walk) == Status::kOk);
  std::size_t corridor = rec.nodes.size();
  for (std::size_t i = 0; i < rec.nodes.size(); ++i) {
    std::size_t away = 0;
    for (const RecordedView& v : rec.nodes[i].views)
      away += scan_of(rec.nodes[i], v) != rec.nodes[i].scan ? 1 : 0;
    if (rec.nodes[i].name == "corridor") {
      corridor = i;
      // Measured: two stations, 8 pan directions each.
      LONGS_EQUAL(16, away);
    } else if (rec.nodes[i].name.rfind("office", 0) == 0) {
      LONGS_EQUAL(0, away);  // the camera at a 3.3 x 4 m office's node point sees all of it
    }
  }
  CHECK(corridor < rec.nodes.size());
  RecordingMapReport report;
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
  const std::vector<std::string> with = labels_at(g_map, "corridor");
  CHECK_TRUE(holds(with, "sign_cor"));    // east end wall
  CHECK_TRUE(holds(with, "notice_cor"));  // west end wall
  // Their features, put in the world by the corridor's true pose, lie where the objects' surface
  // features are: stereo noise and the station scans' matched poses. Measured: median 31.4 mm,
  // worst 116 mm.
  std::vector<double> err;
  for (std::size_t i = 0; i < g_map.node_count(); ++i) {
    if (std::string("corridor") != g_map.node(i).name.text) continue;
    for (std::uint16_t o : g_map.node(i).objects) {
      const std::string label = g_map.object(o).label.text;
      if (label != "sign_cor" && label != "notice_cor") continue;
      std::size_t k = 0;
      while (k < w.objects.size() && w.objects[k].label != label) ++k;
      CHECK(k < w.objects.size());
      for (const algo::Feature& f : g_map.features_of(o)) {
        const algo::Point2 q =
            algo::transform(w.nodes[corridor].pose, algo::Point2{f.position_mm.x_mm, f.position_mm.y_mm});
        double best = 1e18;
        for (int j = 0; j < w.objects[k].feature_count; ++j) {
          double pos[3], normal[3];
          sim.object_feature(k, j, pos, normal);
          best = std::min(
              best, std::hypot(std::hypot(pos[0] - q.x_mm, pos[1] - q.y_mm), pos[2] - f.position_mm.z_mm));
        }
        err.push_back(best);
      }
    }
  }
  CHECK(err.size() >= 40);
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2];
  const std::string got =
      "median " + std::to_string(median) + " mm, worst " + std::to_string(err.back()) + " mm";
  CHECK_TEXT(median < 40.0, got.c_str());
  CHECK_TEXT(err.back() < 145.0, got.c_str());
  // Without stations neither end's poster is in the map.
  MapperWalkOptions none;
  none.station_reach_mm = 0.0;
  CHECK(record_mapping(sim, none, &rec) == Status::kOk);
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_other, &report) == Status::kOk);
  const std::vector<std::string> without = labels_at(g_other, "corridor");
  CHECK_FALSE(holds(without, "sign_cor"));
  CHECK_FALSE(holds(without, "notice_cor"));
}

TEST(MapFromRecording, ARecordingWrittenAndReadBackGivesTheSameMap) {
  const Simulator home(builtin_home());
  Recording rec;
  CHECK(build_map(home, MapBuildOptions{}, &g_map, nullptr, &rec) == Status::kOk);
  char dir[] = "/tmp/hybridloc_recording_XXXXXX";
  CHECK(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/home.rec";
  std::string error;
  CHECK_TEXT(write_recording(path, rec, &error), error.c_str());
  Recording back;
  CHECK_TEXT(load_recording(path, &back, &error), error.c_str());
  RecordingMapReport report;
  CHECK(build_map_from_recording(back, RecordingMapOptions{}, &g_other, &report) == Status::kOk);
  STRCMP_EQUAL("", test::map_difference(g_map, g_other));
  unlink(path.c_str());
  rmdir(dir);
}

TEST(MapFromRecording, AStepWhoseOdometryTurnedFifteenDegreesWrongIsStillMatched) {
  // Odometry errs most turning on the spot. One step of the home's walk gets 15 degrees more turn than
  // the robot made (every later odometry pose turned with it): more than a match corrects from that
  // guess (10 degrees), so the step is matched again from turned guesses; the arcs stay as good.
  const Simulator home(builtin_home());
  Recording rec;
  CHECK(record_mapping(home, MapperWalkOptions{}, &rec) == Status::kOk);
  const std::size_t k = rec.nodes[1].scan + 2;  // a walk scan between the hall and the living room
  const algo::Pose2 before = rec.scans[k - 1].odometry;
  const algo::Pose2 turn = algo::compose(algo::compose(before, algo::Pose2{0.0, 0.0, algo::deg_to_rad(15.0)}),
                                         algo::inverse(before));
  for (std::size_t i = k; i < rec.scans.size(); ++i)
    rec.scans[i].odometry = algo::compose(turn, rec.scans[i].odometry);
  RecordingMapReport report;
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
  LONGS_EQUAL(0, report.steps_odometry);
  LONGS_EQUAL(1, report.steps_turned);
  const PoseErrors e = arc_errors(home.world(), g_map);
  CHECK_TEXT(e.worst_mm < 45.0, std::to_string(e.worst_mm).c_str());
  CHECK_TEXT(e.worst_deg < 0.8, std::to_string(e.worst_deg).c_str());
}

TEST(MapFromRecording, ABadRecordingIsRefusedWithTheReason) {
  Recording rec;
  RecordingMapReport report;
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kNoNodes);
  STRCMP_CONTAINS("no 'node' record", report.failure.c_str());
  const Simulator home(builtin_home());
  CHECK(record_mapping(home, MapperWalkOptions{}, &rec) == Status::kOk);
  rec.scans[rec.nodes[2].scan].points_mm.clear();  // a node where the lasers saw nothing
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kEmptyInput);
  STRCMP_CONTAINS("node 'living': its scan has no points", report.failure.c_str());
  // A mapper who walks into a wall: no free path between two node points.
  World walled = builtin_home();
  walled.nodes[1].pose.x_mm = 50.0;  // hall moved into the outer wall
  MapperWalkReport walk;
  CHECK(record_mapping(Simulator(walled), MapperWalkOptions{}, &rec, &walk) == Status::kInvalidArgument);
  STRCMP_CONTAINS("no free path", walk.failure.c_str());
}
