// End to end, issue 23 items 6, 8 and 9: the built hybridloc-fw given files that are not regular files
// (a FIFO as the map, a directory as the config), a request that is not UTF-8, and sim_place into a wall.
// Each run is bounded by `timeout`, so a start that blocks fails the test instead of hanging it.
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "hybridloc/base/utf8.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

struct FwRun {
  int exit_code = -1;  // 124: timeout killed it
  std::vector<std::string> answers;
  std::string errors;
};

std::string scratch_dir() {
  static char d[64] = {};
  if (d[0] == '\0') {
    char tmpl[] = "/tmp/hybridloc-fw-inputs-XXXXXX";
    const char* made = mkdtemp(tmpl);
    std::snprintf(d, sizeof d, "%s", made != nullptr ? made : "/tmp");
  }
  return d;
}

std::string slurp(const std::string& path) {
  std::string s;
  FILE* f = fopen(path.c_str(), "rb");
  if (f == nullptr) return s;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  fclose(f);
  return s;
}

// hybridloc-fw with `options`, the requests on stdin, at most 60 s.
FwRun run_fw(const std::string& options, const std::vector<std::string>& requests) {
  FwRun r;
#ifdef HYBRIDLOC_FW_BINARY
  const std::string in = scratch_dir() + "/requests", err = scratch_dir() + "/stderr";
  FILE* f = fopen(in.c_str(), "wb");
  for (const std::string& q : requests) fprintf(f, "%s\n", q.c_str());
  fclose(f);
  const std::string cmd =
      "timeout 60 " + std::string(HYBRIDLOC_FW_BINARY) + " " + options + " --stdio < " + in + " 2> " + err;
  r.answers = hybridloc::test::run_lines(cmd, &r.exit_code);
  r.errors = slurp(err);
#else
  (void)options;
  (void)requests;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return r;
}

bool has(const std::string& s, const std::string& text) {
  return s.find(text) != std::string::npos;
}

const char* kHealth = "{\"cmd\":\"health\"}";
const char* kStop = "{\"cmd\":\"stop\"}";
// The sim board on a map that is not there: the service stays up (the map is reported), enough for
// the files and the requests tested here.
const std::string kSim = "--board sim --sim-world home --sim-camera features";

}  // namespace

TEST_GROUP(FirmwareFiles){};

TEST(FirmwareFiles, AFifoAsMapIsRefusedWithoutBlocking) {
  const std::string fifo = scratch_dir() + "/map.fifo";
  unlink(fifo.c_str());
  CHECK(mkfifo(fifo.c_str(), 0600) == 0);
  const FwRun r = run_fw(kSim + " --map " + fifo, {kHealth, kStop});  // nobody writes the FIFO
  unlink(fifo.c_str());
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());  // not 124: the start did not block
  CHECK_EQUAL(2u, r.answers.size());
  CHECK_TEXT(has(r.answers[0], "\"loaded\":false"), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[0], "map file " + fifo + ": a FIFO, not a regular file"), r.answers[0].c_str());
  // A directory and a device as the map likewise.
  const FwRun dir = run_fw(kSim + " --map " + scratch_dir(), {kHealth, kStop});
  CHECK_TEXT(has(dir.answers.at(0), ": a directory, not a regular file"), dir.answers.at(0).c_str());
  const FwRun dev = run_fw(kSim + " --map /dev/zero", {kHealth, kStop});
  CHECK_TEXT(has(dev.answers.at(0), "map file /dev/zero: a character device, not a regular file"),
             dev.answers.at(0).c_str());
}

TEST(FirmwareFiles, ADirectoryAsConfigIsRefused) {
  const std::string d = scratch_dir();
  const FwRun r = run_fw("--board robot --map " + d + "/none.map --config " + d, {kStop});
  LONGS_EQUAL_TEXT(2, r.exit_code, r.errors.c_str());  // the board cannot run (docs/firmware.md)
  CHECK_TEXT(has(r.errors, "config " + d + ": a directory, not a regular file"), r.errors.c_str());
  const std::string fifo = d + "/robot.conf.fifo";
  unlink(fifo.c_str());
  CHECK(mkfifo(fifo.c_str(), 0600) == 0);
  const FwRun f = run_fw("--board robot --map " + d + "/none.map --config " + fifo, {kStop});
  unlink(fifo.c_str());
  LONGS_EQUAL_TEXT(2, f.exit_code, f.errors.c_str());  // not 124
  CHECK_TEXT(has(f.errors, "a FIFO, not a regular file"), f.errors.c_str());
}

TEST(FirmwareFiles, ABaudRateTheLasersDoNotSpeakStopsTheStartWithItsLine) {
  const std::string conf = scratch_dir() + "/robot.conf";
  FILE* f = fopen(conf.c_str(), "wb");
  fprintf(f,
          "# robot\ncan_interface = can0\npan_node = 5\ntilt_node = 6\n\nlaser_front = /dev/ttyUSB0\n"
          "laser_baud = 12345\n");
  fclose(f);
  const FwRun r = run_fw("--board robot --map " + scratch_dir() + "/none.map --config " + conf, {kStop});
  unlink(conf.c_str());
  LONGS_EQUAL_TEXT(2, r.exit_code, r.errors.c_str());
  CHECK_TEXT(
      has(r.errors, "config " + conf +
                        ": line 7: laser_baud 12345: the LMS2xx speaks 9600, 19200, 38400 or 500000 baud"),
      r.errors.c_str());
}

TEST(FirmwareFiles, ARequestThatIsNotUtf8GetsAValidJsonRefusal) {
  const FwRun r = run_fw(kSim + " --map " + scratch_dir() + "/none.map", {"{\"cmd\":\"\xff\xfe\"}", kStop});
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  CHECK_EQUAL(2u, r.answers.size());
  CHECK_TEXT(is_utf8(r.answers[0].data(), r.answers[0].size()), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[0], "a string that is not UTF-8"), r.answers[0].c_str());
  CHECK_TEXT(!has(r.answers[0], "\xff"), r.answers[0].c_str());
}

TEST_GROUP(SimBoard){};

TEST(SimBoard, SimPlaceInsideAWallIsRefused) {
  const FwRun r =
      run_fw(kSim + " --map " + scratch_dir() + "/none.map",
             {
                 "{\"cmd\":\"sim_place\",\"x_mm\":3000,\"y_mm\":2800,\"theta_deg\":0}",  // wall_mid_b
                 "{\"cmd\":\"sim_place\",\"x_mm\":1000,\"y_mm\":4500,\"theta_deg\":0}",  // a bed
                 "{\"cmd\":\"sim_place\",\"x_mm\":-5,\"y_mm\":0,\"theta_deg\":0}",
                 "{\"cmd\":\"sim_place\",\"x_mm\":6500,\"y_mm\":1500,\"theta_deg\":30}",  // living room
                 kStop,
             });
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  CHECK_EQUAL(5u, r.answers.size());
  CHECK_TEXT(has(r.answers[0], "bad sim_place: (3000.0, 2800.0) is inside an obstacle ('wall_mid_b')"),
             r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[1], "is inside an obstacle ('bed"), r.answers[1].c_str());
  CHECK_TEXT(has(r.answers[2], "(-5.0, 0.0): the pose is outside the world's free space"),
             r.answers[2].c_str());
  CHECK_TEXT(has(r.answers[3], "\"status\":\"placed\""), r.answers[3].c_str());
}
