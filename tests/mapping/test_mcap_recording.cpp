// MCAP recordings (mapping/include/hybridloc/mapping/mcap_recording.h) written here with hal::McapWriter
// and hand-encoded CDR (mapping/mcap_walk_writer.h): a walk in a box room read back into a Recording
// (odometry interpolated, thinning, flattened views with stations, pixels), the info of `recording info`,
// a sweep without its mark dropped, a cut file read to its last complete record and built, a walk
// without odometry, the view images, and the map with labels.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording_map.h"
#include "mapping/mcap_walk_writer.h"
#include "mapping/room_scans.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;
using hybridloc::test::McapBytes;
using hybridloc::test::McapWalkWriter;
using hybridloc::test::TestFeature;

namespace {

algo::Map g_mcap_map;  // megabytes: static storage

const test::Box kRoom{0.0, 0.0, 6000.0, 4000.0};
const test::Box kPillar{2800.0, 2600.0, 3300.0, 3100.0};
constexpr std::uint64_t kSecond = 1000000000ull;

std::vector<std::pair<double, double>> points_at(const algo::Pose2& pose) {
  std::vector<std::pair<double, double>> out;
  for (const algo::Point2& p : test::scan_at(pose, kRoom, kPillar)) out.push_back({p.x_mm, p.y_mm});
  return out;
}

// n features of a view at pixels (10 + 2i, 20), distinct descriptors.
std::vector<TestFeature> features(int n, float seed) {
  std::vector<TestFeature> out;
  for (int i = 0; i < n; ++i) {
    TestFeature f;
    f.u_px = 10.0f + 2.0f * static_cast<float>(i);
    f.v_px = 20.0f;
    f.strength = 1.0f + static_cast<float>(i);
    f.x_m = 2.0;
    f.y_m = 0.05 * i;
    f.z_m = 1.0;
    for (int d = 0; d < 36; ++d)
      f.descriptor.push_back(std::sin(seed + 0.7f * static_cast<float>(i * 36 + d)));
    out.push_back(f);
  }
  return out;
}

struct WalkOptions {
  bool odometry = true;
  bool unmarked_sweep = true;  // a last sweep ("den") without its mark
};

// kitchen (node point at (1000, 1000), a station at (2000, 1500)), then hall at (4500, 2000); scans every
// 500 mm between; odometry = truth + a drift of 2 % in x.
McapBytes box_walk(const WalkOptions& o, std::vector<algo::Pose2>* truth = nullptr) {
  McapWalkWriter w(o.odometry);
  std::uint64_t t = kSecond;
  auto scan = [&](const algo::Pose2& p) {
    w.scan(t, p.x_mm * 1.02, p.y_mm, p.theta_rad, points_at(p));
    if (truth != nullptr) truth->push_back(p);
    const std::uint64_t stamp = t;
    t += kSecond / 10;
    return stamp;
  };
  const std::vector<std::uint8_t> image(8 * 6, 77);
  std::uint64_t s = scan({1000, 1000, 0.0});
  scan({1000, 1000, 0.0});  // standing still: thinned
  w.view(t, "kitchen", 0, 0, 0.0, 0.0, features(12, 1.0f), &image, 8, 6);
  w.view(t + 1, "kitchen", 0, 1, 3.14, 0.0, features(3, 2.0f));
  w.mark(t + 2, "kitchen", 0, 2, s);
  t += kSecond;
  scan({1500, 1250, 0.2});
  s = scan({2000, 1500, 0.4});
  w.view(t, "kitchen", 1, 0, 0.0, 0.0, features(4, 3.0f));
  w.mark(t + 1, "kitchen", 1, 1, s);
  t += kSecond;
  scan({2500, 1600, 0.3});
  scan({3000, 1800, 0.2});
  scan({3500, 1900, 0.1});
  scan({4000, 2000, 0.0});
  s = scan({4500, 2000, 0.0});
  w.view(t, "hall", 0, 0, 0.5, 0.1, features(5, 4.0f));
  w.mark(t + 1, "hall", 0, 1, s);
  t += kSecond;
  if (o.unmarked_sweep) {
    scan({5000, 2000, 0.0});
    w.view(t, "den", 0, 0, 0.0, 0.0, features(2, 5.0f));
  }
  return w.close();
}

std::string temp_path(const char* tag) {
  char path[128];
  std::snprintf(path, sizeof path, "/tmp/hybridloc_mcap_%s_%d.mcap", tag, static_cast<int>(getpid()));
  return path;
}

struct TempFile {
  explicit TempFile(const char* tag, const McapBytes& bytes) : path(temp_path(tag)) {
    CHECK(test::write_file(path, bytes));
  }
  ~TempFile() { unlink(path.c_str()); }
  std::string path;
};

const McapTopicInfo* topic(const McapRecordingInfo& info, const char* name) {
  for (const McapTopicInfo& t : info.topics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

}  // namespace

TEST_GROUP(McapRecording){void setup() override{g_mcap_map.clear();
}
}
;

TEST(McapRecording, AWalkReadsBackWithItsNodesViewsAndStations) {
  const TempFile f("walk", box_walk(WalkOptions()));
  Recording rec;
  McapRecordingInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_mcap_recording(f.path, McapReadOptions(), &rec, &info, &error), error.c_str());
  // 10 scans, the one standing still thinned.
  LONGS_EQUAL(9, rec.scans.size());
  LONGS_EQUAL(2, rec.nodes.size());
  const RecordedNode& kitchen = rec.nodes[0];
  STRCMP_EQUAL("kitchen", kitchen.name.c_str());
  LONGS_EQUAL(0, kitchen.scan);
  LONGS_EQUAL(3, kitchen.views.size());
  CHECK(kitchen.views[0].scan == RecordedView::kAtNodePoint);
  LONGS_EQUAL(0, kitchen.views[1].station);
  DOUBLES_EQUAL(3.14, kitchen.views[1].pan_rad, 1e-12);
  LONGS_EQUAL(1, kitchen.views[2].station);
  LONGS_EQUAL(2, kitchen.views[2].scan);  // the station's scan
  LONGS_EQUAL(12 + 3 + 4, kitchen.features.size());
  LONGS_EQUAL(2, kitchen.features[12 + 3].view);
  DOUBLES_EQUAL(14.0, kitchen.features[2].u_px, 0.0);
  DOUBLES_EQUAL(20.0, kitchen.features[2].v_px, 0.0);
  DOUBLES_EQUAL(2000.0, kitchen.features[2].feature.position_mm.x_mm, 1e-3);
  DOUBLES_EQUAL(100.0, kitchen.features[2].feature.position_mm.y_mm, 1e-3);
  STRCMP_EQUAL("hall", rec.nodes[1].name.c_str());
  LONGS_EQUAL(7, rec.nodes[1].scan);
  // The odometry pose of the scans (m in the file, mm here).
  DOUBLES_EQUAL(2040.0, rec.scans[2].odometry.x_mm, 1e-6);
  DOUBLES_EQUAL(0.4, rec.scans[2].odometry.theta_rad, 1e-9);
  CHECK(rec.scans[2].has_odometry);
  // A wall 1000 mm behind the node point (x = 0): the bin at bearing pi.
  bool behind = false;
  for (const algo::Point2& p : rec.scans[0].points_mm)
    behind = behind || (std::fabs(p.x_mm + 1000.0f) < 2.0f && std::fabs(p.y_mm) < 10.0f);
  CHECK(behind);
  // The info.
  CHECK(info.complete);
  LONGS_EQUAL(2, info.nodes);
  LONGS_EQUAL(4, info.views);
  const McapTopicInfo* scans = topic(info, "/scan");
  CHECK(scans != nullptr);
  LONGS_EQUAL(10, scans->count);
  STRCMP_EQUAL("sensor_msgs/msg/LaserScan", scans->type.c_str());
  LONGS_EQUAL(10, topic(info, "/odom")->count);
  LONGS_EQUAL(3, topic(info, "/hybridloc/node")->count);
  LONGS_EQUAL(1, topic(info, "/stereo/left/image_rect")->count);
  std::uint64_t sum = 0;
  for (const McapTopicInfo& t : info.topics) sum += t.count;
  CHECK(sum == info.messages);
  CHECK(info.end_ns > info.start_ns);
  STRCMP_EQUAL("ros2", info.profile.c_str());
  McapRecordingInfo only;
  CHECK(read_mcap_info(f.path, &only, &error));
  CHECK(only.messages == info.messages);
  LONGS_EQUAL(4, only.views);
}

TEST(McapRecording, OdometryIsInterpolatedAtTheScansStamps) {
  McapWalkWriter w;
  const std::vector<std::pair<double, double>> pts = points_at({1000, 1000, 0});
  w.message(McapWalkWriter::kOdom, 0, test::cdr_odometry(0, 0.0, 0.0, 3.0));
  w.message(McapWalkWriter::kScan, kSecond, test::cdr_laser_scan(kSecond, test::ranges_of_points(pts)));
  w.message(McapWalkWriter::kOdom, 2 * kSecond, test::cdr_odometry(2 * kSecond, 1.0, 0.5, -3.0));
  w.message(McapWalkWriter::kNode, 3 * kSecond, test::cdr_node_mark(kSecond, "a", 0, 0));
  const TempFile f("interp", w.close());
  Recording rec;
  std::string error;
  CHECK_TRUE_TEXT(read_mcap_recording(f.path, McapReadOptions(), &rec, nullptr, &error), error.c_str());
  LONGS_EQUAL(1, rec.scans.size());
  DOUBLES_EQUAL(500.0, rec.scans[0].odometry.x_mm, 1e-6);
  DOUBLES_EQUAL(250.0, rec.scans[0].odometry.y_mm, 1e-6);
  // From 3 rad to -3 rad the short way (through pi): half-way is pi.
  DOUBLES_EQUAL(M_PI, std::fabs(rec.scans[0].odometry.theta_rad), 1e-9);
  LONGS_EQUAL(1, rec.nodes.size());
  LONGS_EQUAL(0, rec.nodes[0].views.size());
}

TEST(McapRecording, AWalkWithoutOdometryKeepsEveryScanAndSaysSo) {
  WalkOptions o;
  o.odometry = false;
  const TempFile f("noodom", box_walk(o));
  Recording rec;
  McapRecordingInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_mcap_recording(f.path, McapReadOptions(), &rec, &info, &error), error.c_str());
  LONGS_EQUAL(10, rec.scans.size());
  for (const RecordedScan& s : rec.scans) CHECK_FALSE(s.has_odometry);
  CHECK(topic(info, "/odom") == nullptr);
  // Ignoring /odom of a walk that has it gives the same.
  const TempFile g("withodom", box_walk(WalkOptions()));
  McapReadOptions ignore;
  ignore.odometry = false;
  CHECK(read_mcap_recording(g.path, ignore, &rec, &info, &error));
  LONGS_EQUAL(10, rec.scans.size());
  CHECK_FALSE(rec.scans[3].has_odometry);
}

TEST(McapRecording, ACutWalkReadsToItsLastCompleteRecordAndBuildsTheNodesItHolds) {
  const McapBytes whole = box_walk(WalkOptions());
  // Find where the hall's mark ends: a cut just before it loses hall.
  Recording full;
  std::string error;
  {
    const TempFile f("whole", whole);
    CHECK(read_mcap_recording(f.path, McapReadOptions(), &full, nullptr, &error));
  }
  std::size_t cut_hall = 0;
  for (std::size_t cut = whole.size() - 1; cut > 97; cut -= 97) {
    const TempFile f("cut", McapBytes(whole.begin(), whole.begin() + static_cast<long>(cut)));
    Recording rec;
    McapRecordingInfo info;
    CHECK_TRUE_TEXT(read_mcap_recording(f.path, McapReadOptions(), &rec, &info, &error), error.c_str());
    CHECK_FALSE(info.complete);
    CHECK(info.incomplete_reason.find("summary missing") == 0 ||
          info.incomplete_reason.find("trailing") != std::string::npos);
    CHECK(info.bytes_read <= cut);
    if (rec.nodes.size() == 1 && cut_hall == 0) cut_hall = cut;
    if (cut_hall != 0) break;
  }
  CHECK(cut_hall > 0);
  const TempFile f("cut1", McapBytes(whole.begin(), whole.begin() + static_cast<long>(cut_hall)));
  Recording rec;
  McapRecordingInfo info;
  CHECK(read_mcap_recording(f.path, McapReadOptions(), &rec, &info, &error));
  LONGS_EQUAL(1, rec.nodes.size());
  LONGS_EQUAL(1, info.nodes);
  CHECK(info.messages > 0);
  RecordingMapReport report;
  CHECK_TRUE_TEXT(build_map_from_recording(rec, RecordingMapOptions(), &g_mcap_map, &report) == Status::kOk,
                  report.failure.c_str());
  LONGS_EQUAL(1, g_mcap_map.node_count());
}

TEST(McapRecording, ViewImagesAreReadOnDemand) {
  const TempFile f("images", box_walk(WalkOptions()));
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::string error;
  CHECK_TRUE_TEXT(read_mcap_view_image(f.path, "kitchen", 0, &width, &height, &pixels, &error),
                  error.c_str());
  LONGS_EQUAL(8, width);
  LONGS_EQUAL(6, height);
  LONGS_EQUAL(48, pixels.size());
  LONGS_EQUAL(77, pixels[47]);
  CHECK_FALSE(read_mcap_view_image(f.path, "kitchen", 1, &width, &height, &pixels, &error));
  CHECK(error.find("has no image") != std::string::npos);
  CHECK_FALSE(read_mcap_view_image(f.path, "kitchen", 3, &width, &height, &pixels, &error));
  CHECK(error.find("view 3 out of range (3 views)") != std::string::npos);
  CHECK_FALSE(read_mcap_view_image(f.path, "den", 0, &width, &height, &pixels, &error));
  CHECK(error.find("node \"den\" is not in the recording") != std::string::npos);
}

TEST(McapRecording, RefusesWhatIsNotARecordingByName) {
  Recording rec;
  McapRecordingInfo info;
  std::string error;
  CHECK_FALSE(read_mcap_recording("/nonexistent/walk.mcap", McapReadOptions(), &rec, &info, &error));
  CHECK(error.find("cannot open") != std::string::npos);
  const TempFile text("text", McapBytes{'h', 'e', 'l', 'l', 'o', ',', ' ', 'w', 'o', 'r', 'l', 'd'});
  CHECK_FALSE(read_mcap_recording(text.path, McapReadOptions(), &rec, &info, &error));
  CHECK(error.find("not readable as MCAP") != std::string::npos);
  McapReadOptions other;
  other.topics.scan = "/base_scan";
  const TempFile f("topics", box_walk(WalkOptions()));
  CHECK_FALSE(read_mcap_recording(f.path, other, &rec, &info, &error));
  CHECK(error.find("no /base_scan topic") != std::string::npos);
}

TEST(McapRecording, TheMapOfAWalkWithLabels) {
  std::vector<algo::Pose2> truth;
  const TempFile f("labels", box_walk(WalkOptions(), &truth));
  Recording rec;
  std::string error;
  CHECK(read_mcap_recording(f.path, McapReadOptions(), &rec, nullptr, &error));
  Labels labels;
  CHECK_TRUE_TEXT(parse_labels(R"({"format": "hybridloc-labels", "version": 1,
      "origin": {"x_mm": 1000, "y_mm": 1000, "theta_deg": 0},
      "nodes": [{"name": "kitchen", "views": [{"view": 0, "objects": [
        {"label": "clock", "polygon_px": [[5, 10], [40, 10], [40, 30], [5, 30]]}]}]}]})",
                               &labels, &error),
                  error.c_str());
  CHECK_TRUE_TEXT(apply_labels(labels, &rec, &error), error.c_str());
  RecordingMapReport report;
  CHECK_TRUE_TEXT(build_map_from_recording(rec, RecordingMapOptions(), &g_mcap_map, &report) == Status::kOk,
                  report.failure.c_str());
  LONGS_EQUAL(2, g_mcap_map.node_count());
  LONGS_EQUAL(1, report.nodes[0].objects.size());
  STRCMP_EQUAL("clock", report.nodes[0].objects[0].c_str());
  // The hall where it is (the map frame is the floor plan: origin = the kitchen's node point).
  const algo::Pose2& hall = g_mcap_map.node(1).pose_in_map;
  DOUBLES_EQUAL(4500.0, hall.x_mm, 30.0);
  DOUBLES_EQUAL(2000.0, hall.y_mm, 30.0);
}

TEST(McapRecording, WithoutOdometryTheScansAreMatchedWithoutAGuess) {
  WalkOptions o;
  o.odometry = false;
  const TempFile f("blind", box_walk(o));
  Recording rec;
  std::string error;
  CHECK(read_mcap_recording(f.path, McapReadOptions(), &rec, nullptr, &error));
  rec.origin = algo::Pose2{1000, 1000, 0};
  RecordingMapReport report;
  CHECK_TRUE_TEXT(build_map_from_recording(rec, RecordingMapOptions(), &g_mcap_map, &report) == Status::kOk,
                  report.failure.c_str());
  LONGS_EQUAL(9, report.steps_blind);
  LONGS_EQUAL(9, report.steps_matched);
  const algo::Pose2& hall = g_mcap_map.node(1).pose_in_map;
  DOUBLES_EQUAL(4500.0, hall.x_mm, 30.0);
  DOUBLES_EQUAL(2000.0, hall.y_mm, 30.0);
  DOUBLES_EQUAL(0.0, hall.theta_rad, algo::deg_to_rad(1.0));
}
