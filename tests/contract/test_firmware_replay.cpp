// The replay board end to end: the built hybridloc-fw with `--board replay --recording FILE.mcap`
// localizes the marks of a recorded walk of the built-in home, and answers as the live sim board
// (`--sim-camera features`) does at the same places. The walk is written here with hal::McapWriter
// and the CDR encoders as docs/recording-format.md describes it: for each node point (and one station)
// a walking /scan, the mark's /odom + /scan, per pan direction /pan_tilt/joint_states and
// /hybridloc/features (the sim's feature-level camera at that pose, as the sim board's camera sees
// it), then /hybridloc/node; plus a sweep cut before its mark. Also: a missing, a corrupt and a cut
// recording, replay_goto of unknown nodes and stations, no heap after boot.
#include <stdio.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/math.h"
#include "hybridloc/hal/mcap_writer.h"
#include "hybridloc/hal/ros2_cdr.h"
#include "hybridloc/hal/scan_merger.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"
#include "replay_recording.h"
#include "home_map_file.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

firmware::ReplayRecording g_index;  // the replay board's index, 1.3 MB: static storage
enum class Camera { kFeatures, kRendered };
// The home's map from the camera the sim board will use, written once per run into a temporary file.
std::string map_path(Camera camera) {
  return test::home_map_file(camera == Camera::kRendered ? test::HomeMapCamera::kRendered
                                                         : test::HomeMapCamera::kFeatures);
}

// One place of the walk: a node point (station 0) or a station of that node.
struct Mark {
  std::string node;
  std::uint32_t station = 0;
  algo::Pose2 pose;  // in the world (= the map frame of the home)
};

// Writes the walk's messages through a McapWriter into memory.
class WalkWriter {
 public:
  WalkWriter() : buffer_(32u << 20), sink_(Span<std::uint8_t>(buffer_.data(), buffer_.size())), mcap_(sink_) {
    CHECK(mcap_.open("ros2", "hybridloc test_firmware_replay") == Status::kOk);
    schema(1, hal::kRos2LaserScanSchemaName, hal::kRos2LaserScanSchema);
    schema(2, hal::kRos2OdometrySchemaName, hal::kRos2OdometrySchema);
    schema(3, hal::kRos2JointStateSchemaName, hal::kRos2JointStateSchema);
    schema(4, hal::kHybridlocViewFeaturesSchemaName, hal::kHybridlocViewFeaturesSchema);
    schema(5, hal::kHybridlocNodeMarkSchemaName, hal::kHybridlocNodeMarkSchema);
    const char* topics[] = {"/scan", "/odom", "/pan_tilt/joint_states", "/hybridloc/features",
                            "/hybridloc/node"};
    for (std::uint16_t i = 0; i < 5; ++i) {
      CHECK(mcap_.add_channel(static_cast<std::uint16_t>(i + 1), static_cast<std::uint16_t>(i + 1), topics[i],
                              "cdr") == Status::kOk);
    }
  }

  void scan(const sim::Simulator& sim, const algo::Pose2& pose, std::uint64_t stamp_ns) {
    const std::vector<algo::Point2> points = sim.scan(pose, rng_);
    std::vector<hal::MergedPoint> merged;
    for (const algo::Point2& p : points) {
      hal::MergedPoint m;
      m.x_mm = static_cast<float>(p.x_mm);
      m.y_mm = static_cast<float>(p.y_mm);
      merged.push_back(m);
    }
    std::vector<float> ranges(hal::kScanBins);
    CHECK(hal::scan_points_to_ranges(Span<const hal::MergedPoint>(merged.data(), merged.size()),
                                     Span<float>(ranges.data(), ranges.size())) == Status::kOk);
    hal::Ros2Odometry odom;
    odom.header = header(stamp_ns, "odom");
    odom.child_frame_id = "base_link";
    odom.pose_covariance[0] = -1.0;
    encode_and_write(2, stamp_ns, hal::encode_odometry(odom, out()));
    hal::Ros2LaserScan s;
    s.header = header(stamp_ns, "base_link");
    s.angle_min_rad = static_cast<float>(hal::kScanAngleMinRad);
    s.angle_increment_rad = static_cast<float>(hal::kScanAngleIncrementRad);
    s.angle_max_rad =
        static_cast<float>(hal::kScanAngleMinRad + (hal::kScanBins - 1) * hal::kScanAngleIncrementRad);
    s.range_min_m = 0.01f;
    s.range_max_m = 8.182f;
    s.ranges_m = Span<const float>(ranges.data(), ranges.size());
    encode_and_write(1, stamp_ns, hal::encode_laser_scan(s, out()));
  }

  // One view: the reached angles, then the features the sim's camera sees in direction k.
  void view(const sim::Simulator& sim, const Mark& m, std::uint32_t k, std::uint32_t directions,
            std::uint64_t stamp_ns) {
    double pan = 2.0 * kPi * k / directions;
    if (pan >= kPi) pan -= 2.0 * kPi;
    const char* names[] = {"pan", "tilt"};
    const double position[] = {pan, 0.0};
    hal::Ros2JointState js;
    js.header = header(stamp_ns, "");
    js.names = Span<const char* const>(names, 2);
    js.position = Span<const double>(position, 2);
    encode_and_write(3, stamp_ns, hal::encode_joint_state(js, out()));
    std::vector<sim::FeatureTruth> truth;
    const std::vector<algo::Feature> all = sim.observe_features(m.pose, rng_, &truth);
    std::vector<float> u, v, strength, descriptors;
    std::vector<double> points;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (truth[i].direction != static_cast<int>(k)) continue;
      u.push_back(-1.0f);
      v.push_back(-1.0f);
      strength.push_back(truth[i].strength);
      points.push_back(all[i].position_mm.x_mm / 1000.0);
      points.push_back(all[i].position_mm.y_mm / 1000.0);
      points.push_back(all[i].position_mm.z_mm / 1000.0);
      for (float d : all[i].descriptor.v) descriptors.push_back(d);
    }
    hal::HybridlocViewFeatures vf;
    vf.header = header(stamp_ns, "base_link");
    vf.node = m.node.c_str();
    vf.station = m.station;
    vf.view = k;
    vf.pan_rad = pan;
    vf.descriptor_dim = static_cast<std::uint32_t>(algo::kDescriptorDim);
    vf.u_px = Span<const float>(u.data(), u.size());
    vf.v_px = Span<const float>(v.data(), v.size());
    vf.strength = Span<const float>(strength.data(), strength.size());
    vf.points_m = Span<const double>(points.data(), points.size());
    vf.descriptors = Span<const float>(descriptors.data(), descriptors.size());
    encode_and_write(4, stamp_ns, hal::encode_view_features(vf, out()));
  }

  void node_mark(const Mark& m, std::uint32_t views, std::uint64_t scan_stamp_ns, std::uint64_t now_ns) {
    hal::HybridlocNodeMark nm;
    nm.header = header(scan_stamp_ns, "base_link");
    nm.node = m.node.c_str();
    nm.station = m.station;
    nm.views = views;
    encode_and_write(5, now_ns, hal::encode_node_mark(nm, out()));
  }

  // The whole file's bytes (closed) or the first `keep` of them.
  std::vector<std::uint8_t> bytes(bool close) {
    if (close) CHECK(mcap_.close() == Status::kOk);
    const Span<const std::uint8_t> b = sink_.bytes();
    return std::vector<std::uint8_t>(b.begin(), b.end());
  }

 private:
  void schema(std::uint16_t id, const char* name, const char* text) {
    CHECK(mcap_.add_schema(id, name, "ros2msg",
                           Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text),
                                                    std::char_traits<char>::length(text))) == Status::kOk);
  }
  static hal::Ros2Header header(std::uint64_t stamp_ns, const char* frame) {
    hal::Ros2Header h;
    h.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1000000000u);
    h.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000u);
    h.frame_id = frame;
    return h;
  }
  Span<std::uint8_t> out() { return Span<std::uint8_t>(message_.data(), message_.size()); }
  void encode_and_write(std::uint16_t channel, std::uint64_t stamp_ns, Result<std::size_t> encoded) {
    CHECK_TEXT(encoded.ok(), status_message(encoded.status()));
    CHECK(mcap_.write_message(channel, ++sequence_, stamp_ns, stamp_ns,
                              Span<const std::uint8_t>(message_.data(), encoded.value())) == Status::kOk);
  }

  std::vector<std::uint8_t> buffer_;
  hal::MemoryByteSink sink_;
  hal::McapWriter mcap_;
  std::vector<std::uint8_t> message_ = std::vector<std::uint8_t>(1u << 20);
  std::uint32_t sequence_ = 0;
  algo::Rng rng_{42};
};

// The home's node points, and a station of the first node 400 mm beside it.
std::vector<Mark> walk_marks() {
  const sim::World world = sim::builtin_home();
  std::vector<Mark> marks;
  for (const sim::NodeSpec& n : world.nodes) marks.push_back(Mark{n.name, 0, n.pose});
  const algo::Pose2 p = world.nodes[0].pose;
  marks.push_back(Mark{world.nodes[0].name, 1, algo::Pose2{p.x_mm, p.y_mm + 400.0, p.theta_rad + 0.5}});
  return marks;
}

// The walk as an MCAP file's bytes; `cut_after` > 0: the bytes up to the end of that many marks plus
// half of the next mark's sweep, with no summary (a power cut).
std::vector<std::uint8_t> record_walk(const std::vector<Mark>& marks,
                                      std::size_t* bytes_after_first = nullptr) {
  const sim::Simulator sim(sim::builtin_home());
  const std::uint32_t directions = static_cast<std::uint32_t>(sim.world().camera.directions);
  WalkWriter w;
  std::uint64_t t_ns = 5000000000u;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const Mark& m = marks[i];
    algo::Pose2 before = m.pose;  // a scan on the way there
    before.x_mm += 250.0;
    w.scan(sim, before, t_ns);
    t_ns += 100000000u;
    const std::uint64_t mark_ns = t_ns;
    w.scan(sim, m.pose, mark_ns);
    for (std::uint32_t k = 0; k < directions; ++k) {
      t_ns += 300000000u;
      w.view(sim, m, k, directions, t_ns);
    }
    t_ns += 10000000u;
    w.node_mark(m, directions, mark_ns, t_ns);
    t_ns += 1000000000u;
    if (i == 0 && bytes_after_first != nullptr) *bytes_after_first = w.bytes(false).size();
  }
  // A sweep cut before its mark: its views are not a place.
  const Mark cut{"cut", 0, marks[0].pose};
  w.scan(sim, cut.pose, t_ns);
  for (std::uint32_t k = 0; k < 3; ++k) w.view(sim, cut, k, directions, t_ns + 1000u * (k + 1));
  return w.bytes(true);
}

std::string write_temp(const std::vector<std::uint8_t>& bytes, const char* name) {
  char tmpl[96];
  std::snprintf(tmpl, sizeof tmpl, "/tmp/hybridloc-replay-%s-XXXXXX", name);
  const int fd = mkstemp(tmpl);
  CHECK(fd >= 0);
  CHECK(write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size()));
  close(fd);
  return tmpl;
}

struct Run {
  int exit_code = -1;
  std::vector<std::string> answers;
  std::string errors;
};

// hybridloc-fw with `board_args` on the map of `camera`, the requests on stdin.
Run run_fw(const std::string& board_args, const std::vector<std::string>& requests,
           Camera camera = Camera::kFeatures) {
  Run r;
#ifdef HYBRIDLOC_FW_BINARY
  std::string text;
  for (const std::string& q : requests) text += q + "\n";
  const std::string in = write_temp(std::vector<std::uint8_t>(text.begin(), text.end()), "req");
  char err_tmpl[] = "/tmp/hybridloc-replay-err-XXXXXX";
  close(mkstemp(err_tmpl));
  const std::string cmd = std::string(HYBRIDLOC_FW_BINARY) + " " + board_args + " --map " + map_path(camera) +
                          " --stdio < " + in + " 2> " + err_tmpl;
  r.answers = hybridloc::test::run_lines(cmd, &r.exit_code);
  std::ifstream e(err_tmpl);
  std::stringstream ss;
  ss << e.rdbuf();
  r.errors = ss.str();
  unlink(in.c_str());
  unlink(err_tmpl);
#else
  (void)board_args;
  (void)requests;
  (void)camera;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return r;
}

bool has(const std::string& s, const char* text) {
  return s.find(text) != std::string::npos;
}

double number(const std::string& answer, const char* key) {
  const std::string k = std::string("\"") + key + "\":";
  const std::size_t at = answer.find(k);
  if (at == std::string::npos) return NAN;
  return std::strtod(answer.c_str() + at + k.size(), nullptr);
}

std::string text(const std::string& answer, const char* key) {
  const std::string k = std::string("\"") + key + "\":\"";
  const std::size_t at = answer.find(k);
  if (at == std::string::npos) return "";
  const std::size_t end = answer.find('"', at + k.size());
  return answer.substr(at + k.size(), end - at - k.size());
}

// The answer without its "ms" (the time it took).
std::string without_ms(const std::string& answer) {
  const std::size_t at = answer.find("\"ms\":");
  return at == std::string::npos ? answer : answer.substr(0, at);
}

std::string goto_request(const Mark& m) {
  return "{\"cmd\":\"replay_goto\",\"node\":\"" + m.node + "\",\"station\":" + std::to_string(m.station) +
         "}";
}

std::string place_request(const algo::Pose2& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"cmd\":\"sim_place\",\"x_mm\":%.1f,\"y_mm\":%.1f,\"theta_deg\":%.3f}",
                p.x_mm, p.y_mm, p.theta_rad * 180.0 / kPi);
  return buf;
}

// The whole sweep, every direction in order: a replayed mark answers the same twice, whatever
// direction the mount stood at (a sweep cut short depends on where it starts).
const char* kLocalize = "{\"cmd\":\"localize\",\"sweep\":\"full\"}";
const char* kHealth = "{\"cmd\":\"health\"}";
const char* kStop = "{\"cmd\":\"stop\"}";

// How far apart two answers' places are in the map frame: mm and deg.
void difference(const std::string& a, const std::string& b, double* mm, double* deg) {
  *mm = std::hypot(number(a, "map_x_mm") - number(b, "map_x_mm"),
                   number(a, "map_y_mm") - number(b, "map_y_mm"));
  *deg = std::fabs(std::remainder(number(a, "map_theta_deg") - number(b, "map_theta_deg"), 360.0));
}

}  // namespace

TEST_GROUP(FirmwareReplay){};

// Each mark of the recorded walk localized by the replay board (twice: again and again the same) and
// by the live sim board standing at the same pose: the same answer (status, node), places within 10 mm
// and 0.5 deg of each other and 50 mm / 2 deg of the truth; every node point localized; no heap after
// boot.
TEST(FirmwareReplay, ReplayedMarksAnswerAsLive) {
  const std::vector<Mark> marks = walk_marks();
  const std::string rec = write_temp(record_walk(marks), "walk");
  std::vector<std::string> replay_q{kHealth}, live_q;
  for (const Mark& m : marks) {
    replay_q.insert(replay_q.end(), {goto_request(m), kLocalize, kLocalize});
    live_q.insert(live_q.end(), {place_request(m.pose), kLocalize});
  }
  replay_q.insert(replay_q.end(), {kHealth, kStop});
  live_q.push_back(kStop);
  const Run replay = run_fw("--board replay --recording " + rec, replay_q);
  const Run live = run_fw("--board sim --sim-world home --sim-camera features", live_q);
  unlink(rec.c_str());
  LONGS_EQUAL_TEXT(0, replay.exit_code, replay.errors.c_str());
  LONGS_EQUAL_TEXT(replay_q.size(), replay.answers.size(), replay.errors.c_str());
  LONGS_EQUAL_TEXT(0, live.exit_code, live.errors.c_str());
  LONGS_EQUAL_TEXT(live_q.size(), live.answers.size(), live.errors.c_str());
  CHECK_TEXT(has(replay.answers[0], "\"board\":\"replay\""), replay.answers[0].c_str());
  double worst_mm = 0.0, worst_deg = 0.0, worst_truth_mm = 0.0, worst_truth_deg = 0.0;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const std::string& at = replay.answers[1 + 3 * i];
    const std::string& a = replay.answers[2 + 3 * i];
    const std::string& again = replay.answers[3 + 3 * i];
    const std::string& l = live.answers[2 * i + 1];
    CHECK_TEXT(has(at, "\"status\":\"at_mark\"") && text(at, "node") == marks[i].node, at.c_str());
    // The same answer as live; at the node points themselves: localized.
    CHECK_TEXT(text(a, "status") == text(l, "status"), (a + "\nlive: " + l).c_str());
    CHECK_TEXT(marks[i].station != 0 || text(a, "status") == "localized", a.c_str());
    CHECK_TEXT(has(a, "\"degraded\":[]") && has(a, "\"views\":8"), a.c_str());
    CHECK_TEXT(text(a, "node") == text(l, "node"), (a + "\nlive: " + l).c_str());
    CHECK_TEXT(without_ms(a) == without_ms(again), (a + "\nagain: " + again).c_str());
    double mm = 0.0, deg = 0.0;
    difference(a, l, &mm, &deg);
    worst_mm = std::max(worst_mm, mm);
    worst_deg = std::max(worst_deg, deg);
    const algo::Pose2& t = marks[i].pose;
    worst_truth_mm =
        std::max(worst_truth_mm, std::hypot(number(a, "map_x_mm") - t.x_mm, number(a, "map_y_mm") - t.y_mm));
    worst_truth_deg =
        std::max(worst_truth_deg,
                 std::fabs(std::remainder(number(a, "map_theta_deg") - t.theta_rad * 180.0 / kPi, 360.0)));
  }
  std::printf(
      "\nreplay vs live over %zu marks: worst %.1f mm, %.2f deg; replay vs truth: worst %.1f mm, %.2f deg\n",
      marks.size(), worst_mm, worst_deg, worst_truth_mm, worst_truth_deg);
  CHECK(worst_mm <= 10.0);
  CHECK(worst_deg <= 0.5);
  CHECK(worst_truth_mm <= 50.0);
  CHECK(worst_truth_deg <= 2.0);
  CHECK_TEXT(has(replay.answers[replay_q.size() - 2], "\"allocations_after_boot\":0"),
             replay.answers[replay_q.size() - 2].c_str());
}

namespace {

// The firmware's own recording: the sim board (`camera`) walks to each mark, records it
// (record_node; the second of a name is its station) and localizes there live; the replay board then
// localizes the recorded marks. The same answers (status, node), places within 20 mm and 0.5 deg of
// each other, every node point localized. Measured: features camera 11.1 mm, 0.12 deg (two live
// localizations at one place differ by up to 8.4 mm, 0.18 deg: each reads new scans and features, the
// recording holds one of each); rendered camera 8.6 mm, 0.24 deg (live vs live 8.6 mm, 0.17 deg).
void replay_recorded_walk(Camera camera) {
  const std::vector<Mark> marks = walk_marks();
  char dir[] = "/tmp/hybridloc-replay-dir-XXXXXX";
  CHECK(mkdtemp(dir) != nullptr);
  std::vector<std::string> live_q{
      std::string("{\"cmd\":\"record_start\",\"path\":\"walk.mcap\",\"images\":") +
      (camera == Camera::kRendered ? "true}" : "false}")};
  std::vector<std::string> replay_q;
  for (const Mark& m : marks) {
    live_q.insert(live_q.end(),
                  {place_request(m.pose), "{\"cmd\":\"record_node\",\"name\":\"" + m.node + "\"}", kLocalize,
                   kLocalize});
    replay_q.insert(replay_q.end(), {goto_request(m), kLocalize});
  }
  live_q.insert(live_q.end(), {"{\"cmd\":\"record_stop\"}", kStop});
  replay_q.insert(replay_q.end(), {kHealth, kStop});
  const std::string rec = std::string(dir) + "/walk.mcap";
  const Run live =
      run_fw(std::string("--board sim --sim-world home --sim-camera ") +
                 (camera == Camera::kRendered ? "rendered" : "features") + " --record-dir " + dir,
             live_q, camera);
  const Run replay = run_fw("--board replay --recording " + rec, replay_q, camera);
  unlink(rec.c_str());
  rmdir(dir);
  LONGS_EQUAL_TEXT(live_q.size(), live.answers.size(), live.errors.c_str());
  LONGS_EQUAL_TEXT(replay_q.size(), replay.answers.size(), replay.errors.c_str());
  CHECK_TEXT(has(live.answers[live_q.size() - 2], "\"status\":\"closed\""),
             live.answers[live_q.size() - 2].c_str());
  double worst_mm = 0.0, worst_deg = 0.0, live_mm = 0.0, live_deg = 0.0;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const std::string& recorded = live.answers[2 + 4 * i];
    const std::string& l = live.answers[3 + 4 * i];
    const std::string& l2 = live.answers[4 + 4 * i];
    const std::string& at = replay.answers[2 * i];
    const std::string& a = replay.answers[2 * i + 1];
    CHECK_TEXT(has(recorded, "\"status\":\"recorded\"") && has(recorded, "\"views\":8"), recorded.c_str());
    CHECK_TEXT(number(recorded, "station") == marks[i].station, recorded.c_str());
    CHECK_TEXT(has(at, "\"status\":\"at_mark\"") && has(at, "\"views\":8"), at.c_str());
    CHECK_TEXT(text(a, "status") == text(l, "status") && text(a, "node") == text(l, "node"),
               (a + "\nlive: " + l).c_str());
    CHECK_TEXT(marks[i].station != 0 || text(a, "status") == "localized", a.c_str());
    double mm = 0.0, deg = 0.0;
    difference(a, l, &mm, &deg);
    worst_mm = std::max(worst_mm, mm);
    worst_deg = std::max(worst_deg, deg);
    std::printf("\n  %s/%u: replayed vs live %.1f mm %.2f deg", marks[i].node.c_str(), marks[i].station, mm,
                deg);
    difference(l2, l, &mm, &deg);
    live_mm = std::max(live_mm, mm);
    live_deg = std::max(live_deg, deg);
    std::printf(", live vs live %.1f mm %.2f deg", mm, deg);
  }
  std::printf(
      "\nrecorded by the sim board (%s camera), over %zu marks: replayed vs live worst %.1f mm, %.2f deg; "
      "live vs live "
      "worst %.1f mm, %.2f deg\n",
      camera == Camera::kRendered ? "rendered" : "features", marks.size(), worst_mm, worst_deg, live_mm,
      live_deg);
  CHECK(worst_mm <= 20.0);
  CHECK(worst_deg <= 0.5);
  CHECK_TEXT(has(replay.answers[replay_q.size() - 2], "\"allocations_after_boot\":0"),
             replay.answers[replay_q.size() - 2].c_str());
}

}  // namespace

TEST(FirmwareReplay, ReplaysTheWalkTheSimBoardRecorded) {
  replay_recorded_walk(Camera::kFeatures);
}

// The same with the rendered camera (the default): the service's image path took the features, the
// recording holds the images too.
TEST(FirmwareReplay, ReplaysARenderedWalkWithItsImages) {
  replay_recorded_walk(Camera::kRendered);
}

// replay_goto of a node, a station or a cut sweep the recording does not hold says so by name; the
// robot stays where it was.
TEST(FirmwareReplay, UnknownNodeOrStationIsRefusedByName) {
  const std::vector<Mark> marks = walk_marks();
  const std::string rec = write_temp(record_walk(marks), "walk");
  const std::vector<std::string> q{
      "{\"cmd\":\"replay_goto\",\"node\":\"attic\"}",
      "{\"cmd\":\"replay_goto\",\"node\":\"" + marks[0].node + "\",\"station\":7}",
      "{\"cmd\":\"replay_goto\",\"node\":\"cut\"}",
      "{\"cmd\":\"replay_goto\",\"station\":1}",
      "{\"cmd\":\"replay_goto\",\"node\":\"" + marks[0].node + "\",\"station\":1}",
      kStop};
  const Run r = run_fw("--board replay --recording " + rec, q);
  unlink(rec.c_str());
  LONGS_EQUAL_TEXT(q.size(), r.answers.size(), r.errors.c_str());
  CHECK_TEXT(has(r.answers[0], "bad replay_goto: no node 'attic' in the recording"), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[1], "has no station 7 in the recording (2 of it)"), r.answers[1].c_str());
  CHECK_TEXT(has(r.answers[2], "no node 'cut' in the recording"), r.answers[2].c_str());
  CHECK_TEXT(has(r.answers[3], "bad replay_goto: needs a string \\\"node\\\""), r.answers[3].c_str());
  CHECK_TEXT(has(r.answers[4], "\"status\":\"at_mark\"") && has(r.answers[4], "\"station\":1") &&
                 has(r.answers[4], "\"stations\":2") && has(r.answers[4], "\"views\":8"),
             r.answers[4].c_str());
}

// A recording that is missing or not an MCAP file: the service runs, health says why, localize
// answers not_localized, replay_goto names the reason; nothing allocates.
TEST(FirmwareReplay, MissingOrCorruptRecordingIsReported) {
  const std::string junk = write_temp(std::vector<std::uint8_t>(4096, 0x5a), "junk");
  const std::vector<std::string> q{kHealth, kLocalize, "{\"cmd\":\"replay_goto\",\"node\":\"kitchen\"}",
                                   kHealth, kStop};
  const Run missing = run_fw("--board replay --recording /nonexistent/walk.mcap", q);
  const Run corrupt = run_fw("--board replay --recording " + junk, q);
  unlink(junk.c_str());
  const struct {
    const Run* run;
    const char* why;
  } cases[] = {{&missing, "recording /nonexistent/walk.mcap: cannot open: No such file or directory"},
               {&corrupt, "not a readable MCAP file"}};
  for (const auto& c : cases) {
    LONGS_EQUAL_TEXT(0, c.run->exit_code, c.run->errors.c_str());
    LONGS_EQUAL_TEXT(q.size(), c.run->answers.size(), c.run->errors.c_str());
    CHECK_TEXT(has(c.run->answers[0], c.why), c.run->answers[0].c_str());
    CHECK_TEXT(has(c.run->answers[1], "\"status\":\"not_localized\""), c.run->answers[1].c_str());
    CHECK_TEXT(has(c.run->answers[2], "bad replay_goto: ") && has(c.run->answers[2], c.why),
               c.run->answers[2].c_str());
    CHECK_TEXT(has(c.run->answers[3], "\"allocations_after_boot\":0"), c.run->answers[3].c_str());
  }
}

// A recording cut by a power cut inside the second mark's sweep: the first mark is there, the board
// says the summary is missing, the later marks are not.
TEST(FirmwareReplay, CutRecordingKeepsItsCompleteMarks) {
  const std::vector<Mark> marks = walk_marks();
  std::size_t first_end = 0;
  std::vector<std::uint8_t> bytes = record_walk(marks, &first_end);
  bytes.resize(first_end + (bytes.size() - first_end) / (2 * marks.size()));
  const std::string rec = write_temp(bytes, "cut");
  const std::vector<std::string> q{kHealth, goto_request(marks[0]), kLocalize, goto_request(marks[1]), kStop};
  const Run r = run_fw("--board replay --recording " + rec, q);
  unlink(rec.c_str());
  LONGS_EQUAL_TEXT(q.size(), r.answers.size(), r.errors.c_str());
  CHECK_TEXT(has(r.answers[0], "1 node points and stations") && has(r.answers[0], "summary missing"),
             r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[1], "\"status\":\"at_mark\""), r.answers[1].c_str());
  CHECK_TEXT(has(r.answers[2], "\"status\":\"localized\""), r.answers[2].c_str());
  CHECK_TEXT(has(r.answers[3], ("no node '" + marks[1].node + "'").c_str()), r.answers[3].c_str());
}

// The index itself (firmware/boards/replay_recording.h) over the hand-written walk: every mark with
// its views, the mark's own scan, the cut sweep left out and counted.
TEST(FirmwareReplay, IndexKeepsMarksWithTheirScanAndViews) {
  const std::vector<Mark> marks = walk_marks();
  const std::vector<std::uint8_t> bytes = record_walk(marks);
  hal::MemoryByteSource source(Span<const std::uint8_t>(bytes.data(), bytes.size()));
  CHECK_TEXT(g_index.index(source) == Status::kOk, g_index.reason());
  LONGS_EQUAL(marks.size(), g_index.mark_count());
  LONGS_EQUAL(1, g_index.counters().sweeps_without_mark);
  LONGS_EQUAL(0, g_index.counters().messages_refused);
  CHECK(!g_index.truncated());
  std::uint32_t stations = 0;
  const firmware::ReplayMarkEntry* e = g_index.find(marks[0].node.c_str(), 1, &stations);
  CHECK(e != nullptr);
  LONGS_EQUAL(2, stations);
  LONGS_EQUAL(8, e->views);
  hal::CdrLaserScan scan;
  CHECK(g_index.read_scan(*e, &scan) == Status::kOk);
  CHECK(scan.header.stamp_ns() == e->stamp_ns);  // the scan taken there, not the one on the way
  LONGS_EQUAL(hal::kScanBins, scan.ranges_m.size());
  const Span<const firmware::ReplayView> views = g_index.views(*e);
  for (std::size_t k = 0; k < views.size(); ++k) {
    LONGS_EQUAL(k, views[k].view);
    DOUBLES_EQUAL(0.0, std::remainder(views[k].pan_rad - 2.0 * kPi * k / 8.0, 2.0 * kPi), 1e-9);
    CHECK(views[k].joints_size > 0);
  }
  CHECK(g_index.find("cut", 0, &stations) == nullptr);
  LONGS_EQUAL(0, stations);
}

// More marks than kReplayMarkCapacity: the ones that fit are kept, the rest counted and named.
TEST(FirmwareReplay, IndexOverflowIsAnErrorAndACount) {
  const sim::Simulator sim(sim::builtin_home());
  WalkWriter w;
  for (std::size_t i = 0; i <= firmware::kReplayMarkCapacity; ++i) {
    const std::uint64_t t_ns = 1000000000u + 1000000u * i;
    w.scan(sim, sim.world().nodes[0].pose, t_ns);
    w.node_mark(Mark{"n" + std::to_string(i), 0, sim.world().nodes[0].pose}, 0, t_ns, t_ns + 1000u);
  }
  const std::vector<std::uint8_t> bytes = w.bytes(true);
  hal::MemoryByteSource source(Span<const std::uint8_t>(bytes.data(), bytes.size()));
  CHECK(g_index.index(source) == Status::kCapacityExceeded);
  LONGS_EQUAL(firmware::kReplayMarkCapacity, g_index.mark_count());
  LONGS_EQUAL(1, g_index.counters().marks_dropped);
  CHECK_TEXT(std::string(g_index.reason()).find("1 marks dropped (capacity 256)") != std::string::npos,
             g_index.reason());
}
