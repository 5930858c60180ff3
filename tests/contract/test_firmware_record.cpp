// End to end: the built hybridloc-fw records a mapping walk on the built-in home with the sim board
// (record_start, sim_place steps, record_node at node points and a station, record_stop) as an MCAP
// file (docs/recording-format.md): our walker (support/mcap_walk.h) and, when installed, the reference
// reader @mcap/core (tests/mcap_reference/read.mjs) read it with the counts record_status reported;
// nothing is allocated; a kill -9 mid-walk leaves whole records up to the cut; a file-size limit ends
// the recording at a record boundary with "File too large" and the service goes on localizing.
#include <sys/resource.h>

#include <cmath>
#include <string>
#include <vector>

#include "hybridloc/sim/world.h"
#include "support/mcap_walk.h"
#include "support/run_tool.h"
#include "test_firmware_socket_support.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace fwsock;

namespace {

struct Fw {
  pid_t pid = -1;
  int fd = -1;
  ~Fw() {
    if (fd >= 0) close(fd);
    if (pid > 0) {
      kill(pid, SIGTERM);
      (void)wait_exit(pid, 10.0);
    }
  }
};

// Starts hybridloc-fw on a socket in `dir`, recording into `dir`; `fsize_bytes` > 0: under that
// file-size limit (RLIMIT_FSIZE, inherited at fork).
void start_fw(Fw& fw, const TempDir& dir, const char* camera, const std::string& map,
              rlim_t fsize_bytes = 0) {
  const std::string sock = dir.file("fw.sock");
  const std::vector<std::string> args = {"--board", "sim",      "--sim-camera", camera,         "--map",
                                         map,       "--socket", sock,           "--record-dir", dir.path};
  Stdio io;
  io.stderr_path = dir.file("fw.err");
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  if (fsize_bytes > 0) {
    rlimit lim = old;
    lim.rlim_cur = fsize_bytes;
    CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
  }
  fw.pid = spawn(args, io);
  if (fsize_bytes > 0) CHECK(setrlimit(RLIMIT_FSIZE, &old) == 0);
  fw.fd = wait_connect(sock, 30.0);
  CHECK_TEXT(fw.fd >= 0, slurp(io.stderr_path).c_str());
}

std::string place(int fd, const algo::Pose2& p) {
  char q[160];
  std::snprintf(q, sizeof q, "{\"cmd\":\"sim_place\",\"x_mm\":%.1f,\"y_mm\":%.1f,\"theta_deg\":%.2f}", p.x_mm,
                p.y_mm, p.theta_rad * 180.0 / kPi);
  return ask(fd, q, 20.0);
}

// The count of `topic` in an answer's "topics" object (-1 when absent).
long topic_count(const std::string& answer, const std::string& topic) {
  const std::string k = "\"" + topic + "\":";
  const std::size_t at = answer.find(k, answer.find("\"topics\""));
  return at == std::string::npos ? -1 : std::strtol(answer.c_str() + at + k.size(), nullptr, 10);
}

// The count of `topic` in read.mjs' first line (-1 when absent).
long reference_count(const std::string& line, const std::string& topic) {
  const std::size_t at = line.find("{\"name\":\"" + topic + "\"");
  if (at == std::string::npos) return -1;
  const std::size_t c = line.find("\"count\":", at);
  return c == std::string::npos ? -1 : std::strtol(line.c_str() + c + 8, nullptr, 10);
}

const char* const kTopics[] = {"/scan",
                               "/odom",
                               "/pan_tilt/joint_states",
                               "/stereo/left/image_rect",
                               "/stereo/right/image_rect",
                               "/stereo/left/camera_info",
                               "/stereo/right/camera_info",
                               "/hybridloc/features",
                               "/hybridloc/node"};

// A free pose near `p` (sim_place refuses one inside an obstacle): the first offset placed.
bool place_near(int fd, const algo::Pose2& p, double reach_mm) {
  const double offsets[][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {0.7, 0.7}, {-0.7, -0.7}};
  for (const auto& o : offsets) {
    const algo::Pose2 q{p.x_mm + o[0] * reach_mm, p.y_mm + o[1] * reach_mm, p.theta_rad};
    if (has(place(fd, q), "\"placed\"")) return true;
  }
  return false;
}

bool reference_reader_installed() {
  const std::string dir = std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference";
  return access((dir + "/node_modules/@mcap/core/package.json").c_str(), R_OK) == 0 &&
         hybridloc::test::run_tool("node", "--version").exit_code == 0;
}

}  // namespace

TEST_GROUP(FirmwareRecord){void teardown() override{kill_children();
}
}
;

// The walk of the issue: two node points of the home and a station of the second, with the rendered
// camera's images; the counts of record_status are the file's, by our walker and by @mcap/core.
TEST(FirmwareRecord, AWalkOnTheHomeIsAnMcapFileWithTheCountsReported) {
  const sim::World home = sim::builtin_home();
  CHECK(home.nodes.size() >= 2);
  TempDir dir;
  Fw fw;
  start_fw(fw, dir, "rendered", "/nonexistent/home.map");  // a map is optional while recording
  STRCMP_CONTAINS("\"recording\"", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"walk.mcap\"}").c_str());
  const algo::Pose2 n0 = home.nodes[0].pose, n1 = home.nodes[1].pose;
  STRCMP_CONTAINS("\"placed\"", place(fw.fd, n0).c_str());
  const std::string a0 = ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n0\"}", 60.0);
  STRCMP_CONTAINS("\"status\":\"recorded\",\"node\":\"n0\",\"station\":0,\"views\":8", a0.c_str());
  for (int step = 1; step <= 3; ++step) CHECK(place_near(fw.fd, n0, 150.0 * step));
  STRCMP_CONTAINS("\"placed\"", place(fw.fd, n1).c_str());
  const std::string a1 = ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n1\"}", 60.0);
  STRCMP_CONTAINS("\"node\":\"n1\",\"station\":0,\"views\":8", a1.c_str());
  CHECK(place_near(fw.fd, n1, 400.0));
  const std::string a2 = ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n1\"}", 60.0);
  STRCMP_CONTAINS("\"node\":\"n1\",\"station\":1,\"views\":8", a2.c_str());
  usleep(400000);  // idle: the service records the lasers' scans between requests
  const std::string status = ask(fw.fd, "{\"cmd\":\"record_status\"}");
  STRCMP_CONTAINS("\"state\":\"recording\"", status.c_str());
  CHECK(topic_count(status, "/scan") >= 3 + 5 + 10);  // the marks, the steps and idle scans
  STRCMP_CONTAINS("\"nodes\":2,\"views\":24,", status.c_str());
  const std::string stop = ask(fw.fd, "{\"cmd\":\"record_stop\"}", 20.0);
  STRCMP_CONTAINS("\"status\":\"closed\"", stop.c_str());
  const std::string health = ask(fw.fd, "{\"cmd\":\"health\"}");
  STRCMP_CONTAINS("\"allocations_after_boot\":0", health.c_str());
  STRCMP_CONTAINS("\"recorder\":{\"state\":\"closed\"", health.c_str());

  const hybridloc::test::McapWalk w =
      hybridloc::test::walk_mcap(hybridloc::test::read_bytes(dir.file("walk.mcap")));
  CHECK_TEXT(w.complete(), w.error.c_str());
  CHECK(w.log_times_ordered);
  LONGS_EQUAL(number(stop, "messages"), static_cast<long>(w.messages));
  LONGS_EQUAL(w.messages, w.statistics_messages);
  for (const char* t : kTopics) LONGS_EQUAL_TEXT(topic_count(stop, t), static_cast<long>(w.count(t)), t);
  LONGS_EQUAL(3, w.count("/hybridloc/node"));
  LONGS_EQUAL(24, w.count("/stereo/left/image_rect"));
  LONGS_EQUAL(w.count("/scan"), w.count("/odom"));  // the sim board's odometry
  if (!reference_reader_installed()) return;
  const hybridloc::test::ToolRun ref = hybridloc::test::run_tool(
      "node", std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference/read.mjs " + dir.file("walk.mcap"));
  LONGS_EQUAL_TEXT(0, ref.exit_code, ref.output.c_str());
  const std::string first = ref.output.substr(0, ref.output.find('\n'));
  STRCMP_CONTAINS("\"footer\":true,\"done\":true", first.c_str());
  for (const char* t : kTopics) LONGS_EQUAL_TEXT(topic_count(stop, t), reference_count(first, t), t);
}

// In stdio mode too the service records scans while no request comes (it does not sit in read()). The
// robot's first walk has no map: the program starts without --map, records, and a localize says why it
// cannot answer.
TEST(FirmwareRecord, TheStdioLoopRecordsScansBetweenRequestsWithoutAMap) {
  TempDir dir;
  const std::string cmd =
      std::string(
          "(echo '{\"cmd\":\"record_start\",\"path\":\"idle.mcap\",\"images\":false}'; "
          "sleep 1; echo '{\"cmd\":\"record_stop\"}'; echo '{\"cmd\":\"localize\"}') | ") +
      fw_binary() + " --board sim --sim-camera features --stdio --record-dir " + dir.path + " 2>/dev/null";
  int code = -1;
  const std::vector<std::string> answers = hybridloc::test::run_lines(cmd, &code);
  LONGS_EQUAL(0, code);
  CHECK(answers.size() == 3);
  STRCMP_CONTAINS("no map: started without --map (record mode only)", answers[2].c_str());
  STRCMP_CONTAINS("\"images\":false", answers[0].c_str());
  STRCMP_CONTAINS("\"status\":\"closed\"", answers[1].c_str());
  CHECK(topic_count(answers[1], "/scan") >= 10);
  LONGS_EQUAL(0, topic_count(answers[1], "/stereo/left/image_rect"));
  const hybridloc::test::McapWalk w =
      hybridloc::test::walk_mcap(hybridloc::test::read_bytes(dir.file("idle.mcap")));
  CHECK_TEXT(w.complete(), w.error.c_str());
  LONGS_EQUAL(topic_count(answers[1], "/scan"), static_cast<long>(w.count("/scan")));
  CHECK(w.topic_counts.count("/stereo/left/image_rect") == 0);  // no image channels without images
}

// Paths are file names of the record directory; an existing file is never replaced.
TEST(FirmwareRecord, RecordStartRefusesPathsOutsideTheDirectoryAndExistingFiles) {
  TempDir dir;
  Fw fw;
  start_fw(fw, dir, "features", "/nonexistent/home.map");
  STRCMP_CONTAINS("no '/'", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"../x.mcap\"}").c_str());
  STRCMP_CONTAINS("no '/'", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"/tmp/x.mcap\"}").c_str());
  STRCMP_CONTAINS("must not be . or ..", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"..\"}").c_str());
  STRCMP_CONTAINS("not recording", ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"a\"}").c_str());
  STRCMP_CONTAINS("File exists", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"fw.err\"}").c_str());
  STRCMP_CONTAINS("\"recording\"", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"a.mcap\"}").c_str());
  STRCMP_CONTAINS("already recording", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"b.mcap\"}").c_str());
  STRCMP_CONTAINS("1 to 15 bytes",
                  ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"a-name-of-16-byt\"}").c_str());
  STRCMP_CONTAINS("\"closed\"", ask(fw.fd, "{\"cmd\":\"record_stop\"}").c_str());
  STRCMP_CONTAINS("not recording", ask(fw.fd, "{\"cmd\":\"record_stop\"}").c_str());
}

// The `odom` command feeds the odometry of a board without one; here the sim board's own is used,
// and a stamp older than the last pose is refused.
TEST(FirmwareRecord, OdomPosesAreTakenInTimeOrder) {
  TempDir dir;
  Fw fw;
  start_fw(fw, dir, "features", "/nonexistent/home.map");
  const std::string a =
      ask(fw.fd, "{\"cmd\":\"odom\",\"stamp_us\":5000000,\"x_mm\":10,\"y_mm\":0,\"theta_deg\":0}");
  STRCMP_CONTAINS("\"status\":\"ok\",\"stamp_us\":5000000", a.c_str());
  STRCMP_CONTAINS(
      "older than the last pose",
      ask(fw.fd, "{\"cmd\":\"odom\",\"stamp_us\":4000000,\"x_mm\":10,\"y_mm\":0,\"theta_deg\":0}").c_str());
  STRCMP_CONTAINS("needs numbers", ask(fw.fd, "{\"cmd\":\"odom\",\"x_mm\":10}").c_str());
}

// kill -9 in the middle of a node's sweep: the file holds whole records up to the cut (the first
// node's all there), no summary.
TEST(FirmwareRecord, KillMinusNineLeavesWholeRecordsUpToTheCut) {
  const sim::World home = sim::builtin_home();
  TempDir dir;
  Fw fw;
  start_fw(fw, dir, "rendered", "/nonexistent/home.map");
  STRCMP_CONTAINS("\"recording\"", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"cut.mcap\"}").c_str());
  STRCMP_CONTAINS("\"placed\"", place(fw.fd, home.nodes[0].pose).c_str());
  const std::string a0 = ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n0\"}", 60.0);
  STRCMP_CONTAINS("\"recorded\"", a0.c_str());
  CHECK(send_all(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n1\"}\n"));
  usleep(300000);  // mid-sweep
  kill(fw.pid, SIGKILL);
  LONGS_EQUAL(-2, wait_exit(fw.pid, 10.0));
  fw.pid = -1;
  const hybridloc::test::McapWalk w =
      hybridloc::test::walk_mcap(hybridloc::test::read_bytes(dir.file("cut.mcap")));
  CHECK_TEXT(w.error.empty(), w.error.c_str());
  CHECK(!w.footer);
  CHECK(!w.data_end);
  CHECK(w.messages > static_cast<std::uint64_t>(number(a0, "messages")));  // the first node whole, then more
  LONGS_EQUAL(1, w.count("/hybridloc/node"));
  if (!reference_reader_installed()) return;
  // @mcap/core's stream reader reads the same messages and stops at the cut (not done: no footer).
  const hybridloc::test::ToolRun ref = hybridloc::test::run_tool(
      "node", std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference/read.mjs " + dir.file("cut.mcap"));
  LONGS_EQUAL_TEXT(0, ref.exit_code, ref.output.c_str());
  const std::string first = ref.output.substr(0, ref.output.find('\n'));
  STRCMP_CONTAINS("\"footer\":false,\"done\":false", first.c_str());
  LONGS_EQUAL(static_cast<long>(w.messages), number(first, "messages"));
}

// A file-size limit reached mid-sweep: the answer, record_status and health say "File too large",
// the file ends at a record boundary, and the service still localizes.
TEST(FirmwareRecord, AFileSizeLimitEndsTheRecordingAtARecordBoundary) {
  const sim::World home = sim::builtin_home();
  const std::string map = features_map_path();
  CHECK(!map.empty());
  TempDir dir;
  Fw fw;
  start_fw(fw, dir, "features", map, 40000);
  STRCMP_CONTAINS("\"recording\"", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"full.mcap\"}").c_str());
  STRCMP_CONTAINS("\"placed\"", place(fw.fd, home.nodes[0].pose).c_str());
  const std::string a = ask(fw.fd, "{\"cmd\":\"record_node\",\"name\":\"n0\"}", 60.0);
  STRCMP_CONTAINS("recording failed", a.c_str());
  STRCMP_CONTAINS("File too large", a.c_str());
  const std::string status = ask(fw.fd, "{\"cmd\":\"record_status\"}");
  STRCMP_CONTAINS("\"state\":\"failed\"", status.c_str());
  STRCMP_CONTAINS("File too large", status.c_str());
  STRCMP_CONTAINS("File too large", ask(fw.fd, "{\"cmd\":\"health\"}").c_str());
  const std::string loc = ask(fw.fd, "{\"cmd\":\"localize\"}", 60.0);
  STRCMP_CONTAINS("\"status\":\"localized\"", loc.c_str());
  STRCMP_CONTAINS("\"status\":\"failed\"", ask(fw.fd, "{\"cmd\":\"record_stop\"}").c_str());
  const std::vector<std::uint8_t> bytes = hybridloc::test::read_bytes(dir.file("full.mcap"));
  CHECK(bytes.size() <= 40000);
  const hybridloc::test::McapWalk w = hybridloc::test::walk_mcap(bytes);
  CHECK_TEXT(w.error.empty(), w.error.c_str());
  CHECK(!w.cut);
  LONGS_EQUAL(bytes.size(), w.complete_bytes);
  CHECK(!w.footer);
  LONGS_EQUAL(number(status, "messages"), static_cast<long>(w.messages));
  // The service records again (a new file) after the failure.
  STRCMP_CONTAINS("\"recording\"", ask(fw.fd, "{\"cmd\":\"record_start\",\"path\":\"again.mcap\"}").c_str());
}
