// The map builder (mapping/include/hybridloc/mapping/recording_map.h) on recordings made here by hand,
// with no simulator: scans ray-cast in boxes, odometry given. Scan matching corrects a wrong odometry
// step; drawn regions that share a boundary join their nodes by an arc and regions apart do not; a
// node's landmarks are its labels with enough features, a part seen in two views enters once, the
// strongest features are kept; the origin places the first node; a bad recording is refused with the
// reason.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/mapping/recording.h"
#include "hybridloc/mapping/recording_map.h"
#include "mapping/room_scans.h"
#include "support/map_compare.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;
using hybridloc::test::Box;
using hybridloc::test::scan_at;

namespace {

algo::Map g_map;  // megabytes: static storage
algo::Map g_other;

std::vector<algo::Point2> rectangle(double x0, double y0, double x1, double y1) {
  return {algo::Point2{static_cast<float>(x0), static_cast<float>(y0)},
          algo::Point2{static_cast<float>(x1), static_cast<float>(y0)},
          algo::Point2{static_cast<float>(x1), static_cast<float>(y1)},
          algo::Point2{static_cast<float>(x0), static_cast<float>(y1)}};
}

RecordedNode node_at(const std::string& name, std::size_t scan) {
  RecordedNode n;
  n.name = name;
  n.scan = scan;
  return n;
}

// Three nodes, each in a closed 3 m box of its own 10 m apart along x: no scan matches another, so the
// arcs' poses come from odometry, and the computed regions never touch.
Recording three_boxes() {
  Recording rec;
  rec.source = "three boxes";
  for (int i = 0; i < 3; ++i) {
    const algo::Pose2 at{10000.0 * i, 0.0, 0.0};
    const Box room{at.x_mm - 1500.0, -1500.0, at.x_mm + 1500.0, 1500.0};
    rec.scans.push_back(RecordedScan{at, scan_at(at, room)});
    rec.nodes.push_back(node_at("box" + std::to_string(i), static_cast<std::size_t>(i)));
  }
  return rec;
}

bool has_arc(const RecordingMapReport& report, std::uint16_t from, std::uint16_t to) {
  for (const RecordingMapReport::ArcEntry& a : report.arcs) {
    if (a.from == from && a.to == to) return true;
  }
  return false;
}

// A feature `label` at (x, y, z) whose descriptor is `tone` everywhere.
RecordedFeature feature(const std::string& label, std::size_t view, float x_mm, float tone, float strength) {
  RecordedFeature f;
  f.label = label;
  f.view = view;
  f.strength = strength;
  f.feature.position_mm = algo::Point3{x_mm, 500.0f, 800.0f};
  for (float& v : f.feature.descriptor.v) v = tone;
  return f;
}

}  // namespace

TEST_GROUP(RecordingMap){void setup() override{g_map.clear();
g_other.clear();
}
}
;

TEST(RecordingMap, AWrongOdometryStepIsCorrectedByScanMatching) {
  // One room with a pillar (so that no two places look alike); the robot drives four steps, and the
  // odometry of the third step is 150 mm and 3 degrees wrong.
  const Box room{0.0, 0.0, 6000.0, 4000.0};
  const Box pillar{4000.0, 800.0, 4600.0, 1400.0};
  const algo::Pose2 truth[5] = {{1000.0, 2000.0, 0.0},
                                {1400.0, 2100.0, 0.1},
                                {1800.0, 2200.0, 0.2},
                                {2200.0, 2300.0, 0.25},
                                {2600.0, 2500.0, 0.3}};
  Recording rec;
  algo::Pose2 odometry{};
  for (int k = 0; k < 5; ++k) {
    if (k > 0) {
      algo::Pose2 step = algo::compose(algo::inverse(truth[k - 1]), truth[k]);
      if (k == 3) {
        step.x_mm += 150.0;
        step.theta_rad += algo::deg_to_rad(3.0);
      }
      odometry = algo::compose(odometry, step);
    }
    rec.scans.push_back(RecordedScan{odometry, scan_at(truth[k], room, pillar)});
  }
  rec.origin = truth[0];
  rec.nodes.push_back(node_at("start", 0));
  rec.nodes.push_back(node_at("end", 4));

  RecordingMapReport report;
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
  UNSIGNED_LONGS_EQUAL(4, report.steps_matched);
  UNSIGNED_LONGS_EQUAL(0, report.steps_odometry);
  // The arc and the end node's pose: the truth, not the odometry (150 mm off).
  const algo::Pose2 end_in_start = algo::compose(algo::inverse(truth[0]), truth[4]);
  UNSIGNED_LONGS_EQUAL(1, g_map.edges().size());
  const algo::Pose2 arc = g_map.edges()[0].to_in_from;
  CHECK_TEXT(std::hypot(arc.x_mm - end_in_start.x_mm, arc.y_mm - end_in_start.y_mm) < 40.0,
             ("arc off by " +
              std::to_string(std::hypot(arc.x_mm - end_in_start.x_mm, arc.y_mm - end_in_start.y_mm)) + " mm")
                 .c_str());
  CHECK(std::fabs(algo::wrap_angle_rad(arc.theta_rad - end_in_start.theta_rad)) < algo::deg_to_rad(1.0));
  const algo::Pose2 end = g_map.node(1).pose_in_map;
  CHECK(std::hypot(end.x_mm - truth[4].x_mm, end.y_mm - truth[4].y_mm) < 40.0);
  // The first node stands where the mapper put it on the floor plan.
  DOUBLES_EQUAL(truth[0].x_mm, g_map.node(0).pose_in_map.x_mm, 1e-9);
  DOUBLES_EQUAL(truth[0].y_mm, g_map.node(0).pose_in_map.y_mm, 1e-9);
  // The same recording, the same map; bit for bit.
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_other) == Status::kOk);
  STRCMP_EQUAL("", test::map_difference(g_map, g_other));
}

TEST(RecordingMap, DrawnRegionsThatShareABoundaryGetAnArcAndRegionsApartDoNot) {
  Recording rec = three_boxes();
  rec.nodes[0].region_mm = rectangle(-1500.0, -1500.0, 5000.0, 1500.0);
  rec.nodes[1].region_mm = rectangle(5000.0, -1500.0, 15000.0, 1500.0);
  rec.nodes[2].region_mm = rectangle(15000.0, -1500.0, 21500.0, 1500.0);
  RecordingMapReport report;
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
  UNSIGNED_LONGS_EQUAL(2, report.steps_odometry);
  UNSIGNED_LONGS_EQUAL(0, report.computed_regions);
  UNSIGNED_LONGS_EQUAL(2, report.arcs.size());
  CHECK(has_arc(report, 0, 1));
  CHECK(has_arc(report, 1, 2));

  // Node 2's region drawn as a strip above nodes 0 and 1: it shares 6.5 m of boundary with node 0's.
  rec.nodes[2].region_mm = rectangle(-1500.0, 1500.0, 21500.0, 4000.0);
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk);
  UNSIGNED_LONGS_EQUAL(3, report.arcs.size());
  CHECK(has_arc(report, 0, 2));
  // Its pose: odometry's, the boxes' scans never matched.
  for (const RecordingMapReport::ArcEntry& a : report.arcs) {
    if (a.from != 0 || a.to != 2) continue;
    DOUBLES_EQUAL(20000.0, a.to_in_from.x_mm, 1e-6);
    DOUBLES_EQUAL(0.0, a.to_in_from.y_mm, 1e-6);
  }
  // The region is stored in the node's own frame.
  const algo::MapNode& n2 = g_map.node(2);
  UNSIGNED_LONGS_EQUAL(4, n2.region_mm.size());
  DOUBLES_EQUAL(-21500.0, n2.region_mm[0].x_mm, 1e-3);
  DOUBLES_EQUAL(1500.0, n2.region_mm[0].y_mm, 1e-3);

  // Sharing less boundary than asked for: no arc.
  RecordingMapOptions strict;
  strict.min_shared_boundary_mm = 7000.0;
  CHECK(build_map_from_recording(rec, strict, &g_map, &report) == Status::kOk);
  UNSIGNED_LONGS_EQUAL(2, report.arcs.size());

  // Touching at a corner only: no arc. One region inside the other: an arc.
  rec.nodes[2].region_mm = rectangle(5000.0, 1500.0, 21500.0, 4000.0);
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk);
  CHECK_FALSE(has_arc(report, 0, 2));
  rec.nodes[2].region_mm = rectangle(-1000.0, -1000.0, 1000.0, 1000.0);
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk);
  CHECK(has_arc(report, 0, 2));
}

TEST(RecordingMap, LandmarksAreTheLabelsWithEnoughFeaturesOnePartSeenTwiceEntersOnce) {
  Recording rec = three_boxes();
  rec.nodes.resize(1);
  RecordedNode& node = rec.nodes[0];
  node.views.push_back(RecordedView{0.0, 0.0, RecordedView::kAtNodePoint});
  node.views.push_back(RecordedView{algo::kPi, 0.0, RecordedView::kAtNodePoint});
  for (int k = 0; k < 12; ++k) node.features.push_back(feature("chair", 0, 100.0f * k, 0.1f, 1.0f));
  for (int k = 0; k < 10; ++k) node.features.push_back(feature("lamp", 1, 100.0f * k, 0.2f, 1.0f));
  for (int k = 0; k < 5; ++k) node.features.push_back(feature("", 0, 100.0f * k, 0.3f, 1.0f));
  // The table's 11 features seen again in the other view, 20 mm away: dropped as duplicates.
  for (int k = 0; k < 11; ++k) node.features.push_back(feature("table", 0, 400.0f * k, 0.4f, 1.0f));
  for (int k = 0; k < 11; ++k) node.features.push_back(feature("table", 1, 400.0f * k + 20.0f, 0.4f, 1.0f));
  // More features than an object holds: the strongest stay (strength = position x / 10).
  const int many = static_cast<int>(algo::kMaxFeaturesPerObject) + 40;
  for (int k = 0; k < many; ++k) node.features.push_back(feature("shelf", 0, 10.0f * k, 0.5f, 1.0f * k));

  RecordingMapReport report;
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
  UNSIGNED_LONGS_EQUAL(1, report.nodes.size());
  const RecordingMapReport::NodeEntry& entry = report.nodes[0];
  UNSIGNED_LONGS_EQUAL(3, entry.objects.size());  // sorted by label; lamp has too few
  STRCMP_EQUAL("chair", entry.objects[0].c_str());
  STRCMP_EQUAL("shelf", entry.objects[1].c_str());
  STRCMP_EQUAL("table", entry.objects[2].c_str());
  LONGS_EQUAL(12, entry.object_feature_counts[0]);
  LONGS_EQUAL(static_cast<long>(algo::kMaxFeaturesPerObject), entry.object_feature_counts[1]);
  LONGS_EQUAL(11, entry.object_feature_counts[2]);
  UNSIGNED_LONGS_EQUAL(11, report.duplicates_dropped);
  UNSIGNED_LONGS_EQUAL(720, entry.scan_points);
  UNSIGNED_LONGS_EQUAL(3, g_map.object_count());
  float weakest_x = 1e9f;
  for (const algo::Feature& f : g_map.features_of(1)) weakest_x = std::min(weakest_x, f.position_mm.x_mm);
  DOUBLES_EQUAL(400.0, weakest_x, 1e-3);  // the 40 weakest (x 0 .. 390 mm) left out

  // A lower threshold lets the lamp in.
  RecordingMapOptions eager;
  eager.landmark_min_features = 10;
  CHECK(build_map_from_recording(rec, eager, &g_map, &report) == Status::kOk);
  UNSIGNED_LONGS_EQUAL(4, report.nodes[0].objects.size());
}

TEST(RecordingMap, ABadRecordingIsRefusedWithTheReason) {
  Recording rec;
  RecordingMapReport report;
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kNoNodes);
  STRCMP_CONTAINS("no 'node' record", report.failure.c_str());
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, nullptr, &report) == Status::kInvalidArgument);

  rec = three_boxes();
  rec.nodes[1].scan = 7;
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOutOfRange);
  STRCMP_CONTAINS("node 'box1': its scan is not in the recording", report.failure.c_str());

  rec = three_boxes();
  rec.nodes[2].views.push_back(RecordedView{0.0, 0.0, 3});
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOutOfRange);
  STRCMP_CONTAINS("node 'box2': a view's scan", report.failure.c_str());

  rec = three_boxes();
  rec.nodes[0].features.push_back(feature("chair", 0, 0.0f, 0.1f, 1.0f));  // the node has no view 0
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOutOfRange);
  STRCMP_CONTAINS("node 'box0': a feature's view", report.failure.c_str());

  rec = three_boxes();
  rec.scans[1].points_mm.clear();
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kEmptyInput);
  STRCMP_CONTAINS("node 'box1': its scan has no points", report.failure.c_str());
}

// Issue 23 item 8: a node name or a landmark label that is not UTF-8 never reaches a map (its labels are
// written into the firmware's JSON answers): the build is refused, naming it.
TEST(RecordingMap, ALabelThatIsNotUtf8IsRefusedAtMapBuild) {
  Recording rec = three_boxes();
  rec.nodes[1].name = "box\xff";
  RecordingMapReport report;
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kParseError);
  STRCMP_CONTAINS(": its name is not UTF-8", report.failure.c_str());

  rec = three_boxes();
  rec.nodes.resize(1);
  rec.nodes[0].views.push_back(RecordedView{0.0, 0.0, RecordedView::kAtNodePoint});
  for (int k = 0; k < 12; ++k)
    rec.nodes[0].features.push_back(feature("ch\xc0\xa1ir", 0, 100.0f * k, 0.1f, 1.0f));
  CHECK(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kParseError);
  STRCMP_CONTAINS("node 'box0': landmark 'ch", report.failure.c_str());
  STRCMP_CONTAINS("its label is not UTF-8", report.failure.c_str());
  for (RecordedFeature& f : rec.nodes[0].features) f.label = "chaise \xc3\xa0 bras";  // UTF-8: fine
  CHECK_TEXT(build_map_from_recording(rec, RecordingMapOptions{}, &g_map, &report) == Status::kOk,
             report.failure.c_str());
}
