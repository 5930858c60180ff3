// End to end: the second look through the built hybridloc-fw with the sim board (feature-level
// camera): an ambiguous answer, the robot moved by the suggested motion with sim_place (the sim
// board's drifting odometry follows it), `localize` with "continue":true from the board's odometry,
// then with the motion in the request once the camera is back; the errors of a continue without a
// state; no heap after boot.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/base/math.h"
#include "home_map_file.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

struct Run {
  int exit_code = -1;
  std::vector<std::string> answers;
  std::string errors;
};

Run run_fw(const std::vector<std::string>& requests) {
  Run r;
#ifdef HYBRIDLOC_FW_BINARY
  const std::string map = test::home_map_file(test::HomeMapCamera::kFeatures);
  char in_tmpl[] = "/tmp/hybridloc-fw-look-req-XXXXXX";
  char err_tmpl[] = "/tmp/hybridloc-fw-look-err-XXXXXX";
  const int in_fd = mkstemp(in_tmpl);
  const int err_fd = mkstemp(err_tmpl);
  close(err_fd);
  std::string text;
  for (const std::string& q : requests) text += q + "\n";
  CHECK(write(in_fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  close(in_fd);
  const std::string cmd = std::string(HYBRIDLOC_FW_BINARY) + " --board sim --map " + map +
                          " --sim-world home --sim-camera features --stdio < " + in_tmpl + " 2> " + err_tmpl;
  r.answers = test::run_lines(cmd, &r.exit_code);
  std::ifstream e(err_tmpl);
  std::stringstream ss;
  ss << e.rdbuf();
  r.errors = ss.str();
  unlink(in_tmpl);
  unlink(err_tmpl);
#else
  (void)requests;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return r;
}

bool has(const std::string& s, const char* text) {
  return s.find(text) != std::string::npos;
}

// The number after "key": in `answer`, at or after the first `from` (empty: the start), or NAN.
double number(const std::string& answer, const char* key, const char* from = "") {
  const std::size_t start = answer.find(from);
  if (start == std::string::npos) return NAN;
  const std::string k = std::string("\"") + key + "\":";
  const std::size_t at = answer.find(k, start);
  if (at == std::string::npos) return NAN;
  return std::strtod(answer.c_str() + at + k.size(), nullptr);
}

std::string place(double x_mm, double y_mm, double theta_deg) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"cmd\":\"sim_place\",\"x_mm\":%.1f,\"y_mm\":%.1f,\"theta_deg\":%.2f}",
                x_mm, y_mm, theta_deg);
  return buf;
}

// Bedroom 1 of the home and bedroom 2 look alike to the laser (the rooms are copies of each other):
// without the camera the answer is ambiguous between them.
const double kX = 1300.0, kY = 3500.0, kThetaDeg = 19.0;
const char* kUnplug = "{\"cmd\":\"sim_fault\",\"fault\":\"unplug_camera\"}";
const char* kReplug = "{\"cmd\":\"sim_fault\",\"fault\":\"replug_camera\"}";
const char* kLocalize = "{\"cmd\":\"localize\"}";
const char* kContinue = "{\"cmd\":\"localize\",\"continue\":true}";

}  // namespace

TEST_GROUP(FirmwareLookAgain){};

TEST(FirmwareLookAgain, AnAmbiguousAnswerIsContinuedAfterTheSuggestedMoveWithoutHeapAfterBoot) {
  // First run: the ambiguous answer and its suggested motion.
  const Run first = run_fw({kUnplug, place(kX, kY, kThetaDeg), kLocalize, "{\"cmd\":\"stop\"}"});
  LONGS_EQUAL_TEXT(0, first.exit_code, first.errors.c_str());
  LONGS_EQUAL(4, first.answers.size());
  const std::string& a = first.answers[2];
  CHECK_TEXT(has(a, "\"status\":\"ambiguous\""), a.c_str());
  CHECK_TEXT(has(a, "\"other_place\":\"bedroom2\""), a.c_str());
  CHECK_TEXT(has(a, "\"look\":{\"continued\":false,\"look\":0,\"looks_left\":2"), a.c_str());
  CHECK_TEXT(has(a, "\"suggested_motion\":{\"verdict\":\""), a.c_str());
  CHECK_TEXT(has(a, "\"between\":\"bedroom1\",\"and\":\"bedroom2\""), a.c_str());
  const double mx = number(a, "x_mm", "\"suggested_motion\""), my = number(a, "y_mm", "\"suggested_motion\"");
  CHECK_TEXT(std::isfinite(mx) && std::isfinite(my) && std::hypot(mx, my) > 100.0, a.c_str());
  // The robot drives it (robot frame at the answer: x ahead, y to the left).
  const double t = kThetaDeg * kPi / 180.0;
  const double x2 = kX + mx * std::cos(t) - my * std::sin(t), y2 = kY + mx * std::sin(t) + my * std::cos(t);

  const Run r = run_fw({kContinue, kUnplug, place(kX, kY, kThetaDeg), kLocalize, place(x2, y2, kThetaDeg),
                        kContinue, kReplug, "{\"cmd\":\"localize\",\"continue\":true,\"dx_mm\":5}",
                        "{\"cmd\":\"localize\",\"continue\":true,\"dx_mm\":0,\"dy_mm\":0,"
                        "\"dtheta_deg\":0}",
                        kContinue, "{\"cmd\":\"health\"}", "{\"cmd\":\"stop\"}"});
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL(12, r.answers.size());
  CHECK_TEXT(has(r.answers[0], "cannot continue: no earlier answer to continue: localize first"),
             r.answers[0].c_str());
  // The same board, the same answer (but the CPU time).
  CHECK_TEXT(r.answers[3].substr(0, r.answers[3].find("\"cpu_ms\"")) == a.substr(0, a.find("\"cpu_ms\"")),
             r.answers[3].c_str());
  // The second look, laser alone, the motion from the board's drifting odometry.
  const std::string& c = r.answers[5];
  CHECK_TEXT(has(c, "\"look\":{\"continued\":true,\"look\":1,\"looks_left\":1"), c.c_str());
  CHECK_TEXT(has(c, "\"source\":\"board\""), c.c_str());
  CHECK_TEXT(std::fabs(number(c, "x_mm", "\"motion\"") - mx) < 60.0, c.c_str());
  CHECK_TEXT(std::fabs(number(c, "y_mm", "\"motion\"") - my) < 60.0, c.c_str());
  CHECK_TEXT(has(c, "\"node\":\"bedroom1\""), c.c_str());
  CHECK_TEXT(std::hypot(number(c, "map_x_mm") - x2, number(c, "map_y_mm") - y2) < 50.0, c.c_str());
  CHECK_TEXT(has(c, "\"earlier\":[{\"node\":\"bedroom1\""), c.c_str());
  // A motion must have all three numbers (the state stays).
  CHECK_TEXT(has(r.answers[7], "cannot continue: needs all three numbers dx_mm"), r.answers[7].c_str());
  // With the camera back, the objects tell the rooms apart: bedroom 2 is ruled out.
  const std::string& d = r.answers[8];
  CHECK_TEXT(has(d, "\"status\":\"localized\""), d.c_str());
  CHECK_TEXT(has(d, "\"node\":\"bedroom1\""), d.c_str());
  CHECK_TEXT(has(d, "\"look\":{\"continued\":true,\"look\":2,\"looks_left\":0"), d.c_str());
  CHECK_TEXT(has(d, "\"source\":\"request\""), d.c_str());
  CHECK_TEXT(has(d, "\"ruled_out\":[\"bedroom2\"]"), d.c_str());
  CHECK_TEXT(std::hypot(number(d, "map_x_mm") - x2, number(d, "map_y_mm") - y2) < 50.0, d.c_str());
  CHECK_TEXT(std::fabs(number(d, "map_theta_deg") - kThetaDeg) < 2.0, d.c_str());
  CHECK_TEXT(has(d, "\"suggested_motion\":null"), d.c_str());
  // Localized: nothing to continue.
  CHECK_TEXT(has(r.answers[9], "cannot continue: the last answer was localized"), r.answers[9].c_str());
  const std::string& health = r.answers[10];
  CHECK_TEXT(has(health, "\"allocations_after_boot\":0}"), health.c_str());
  CHECK_TEXT(has(health, "\"localizations\":3"), health.c_str());
}
