// End to end: the built hybridloc-fw binary with the sim board and a map image of the built-in home,
// driven through its command interface (JSON lines on stdin/stdout) as an integrator would: poses
// placed with sim_place and localized, health, faults injected with sim_fault, a corrupt map. The sim
// board's default camera is the rendered one: the service captures its frames through the V4L2
// driver and takes PCA-SIFT features with stereo depth from the pixels, against a map built by the
// same rendered camera; a few tests use the feature-level camera (`--sim-camera features`).
#include <stdio.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/math.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"
#include "home_map_file.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

enum class Camera { kRendered, kFeatures };

// The home's map images (one per camera), written once per test run into temporary files.
std::string home_map_path(Camera camera = Camera::kRendered) {
  return test::home_map_file(camera == Camera::kRendered ? test::HomeMapCamera::kRendered
                                                         : test::HomeMapCamera::kFeatures);
}

struct Run {
  int exit_code = -1;
  std::vector<std::string> answers;  // stdout lines
  std::string errors;                // stderr
};

// Runs hybridloc-fw with the sim board on `map`, the requests on stdin.
Run run_fw(const std::string& map, const std::vector<std::string>& requests,
           Camera camera = Camera::kRendered) {
  Run r;
#ifdef HYBRIDLOC_FW_BINARY
  char in_tmpl[] = "/tmp/hybridloc-fw-req-XXXXXX";
  char err_tmpl[] = "/tmp/hybridloc-fw-err-XXXXXX";
  const int in_fd = mkstemp(in_tmpl);
  const int err_fd = mkstemp(err_tmpl);
  close(err_fd);
  std::string text;
  for (const std::string& q : requests) text += q + "\n";
  CHECK(write(in_fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  close(in_fd);
  const std::string cmd =
      std::string(HYBRIDLOC_FW_BINARY) + " --board sim --map " + map + " --sim-world home --sim-camera " +
      (camera == Camera::kRendered ? "rendered" : "features") + " --stdio < " + in_tmpl + " 2> " + err_tmpl;
  r.answers = hybridloc::test::run_lines(cmd, &r.exit_code);
  std::ifstream e(err_tmpl);
  std::stringstream ss;
  ss << e.rdbuf();
  r.errors = ss.str();
  unlink(in_tmpl);
  unlink(err_tmpl);
#else
  (void)map;
  (void)requests;
  (void)camera;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return r;
}

bool has(const std::string& s, const char* text) {
  return s.find(text) != std::string::npos;
}

// The number after "key": in a JSON answer, or NAN.
double number(const std::string& answer, const char* key) {
  const std::string k = std::string("\"") + key + "\":";
  const std::size_t at = answer.find(k);
  if (at == std::string::npos) return NAN;
  return std::strtod(answer.c_str() + at + k.size(), nullptr);
}

std::string place(double x_mm, double y_mm, double theta_deg) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"cmd\":\"sim_place\",\"x_mm\":%.1f,\"y_mm\":%.1f,\"theta_deg\":%.2f}",
                x_mm, y_mm, theta_deg);
  return buf;
}

const char* kLocalize = "{\"cmd\":\"localize\"}";
const char* kHealth = "{\"cmd\":\"health\"}";
const char* kStop = "{\"cmd\":\"stop\"}";

}  // namespace

TEST_GROUP(FirmwareEndToEnd){};

namespace {

struct PlaceErrors {
  double median_mm = 0.0;  // over the places answered `localized`
  double max_mm = 0.0;
  double worst_deg = 0.0;
  int ambiguous = 0;
};

// 20 random free places of the home, each placed and localized. Every `localized` answer must be
// within 50 mm and 2 deg of the truth in the map frame; at most `max_ambiguous` places may answer
// `ambiguous` instead; nothing else; no heap after boot.
PlaceErrors twenty_places(Camera camera, int max_ambiguous) {
  const std::string map = home_map_path(camera);
  const sim::Simulator simulator(sim::builtin_home());
  algo::Rng rng(20261215);
  std::vector<algo::Pose2> truth;
  std::vector<std::string> requests;
  for (int i = 0; i < 20; ++i) {
    algo::Pose2 p;
    std::string error;
    CHECK_TEXT(sim::random_free_pose(simulator, rng, &p, &error), error.c_str());
    truth.push_back(p);
    requests.push_back(place(p.x_mm, p.y_mm, p.theta_rad * 180.0 / kPi));
    requests.push_back(kLocalize);
  }
  requests.push_back(kHealth);
  requests.push_back(kStop);
  const Run r = run_fw(map, requests, camera);
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL_TEXT(requests.size(), r.answers.size(), r.errors.c_str());
  std::vector<double> errors_mm;
  double worst_deg = 0.0;
  std::string misses;  // every place that is not right, so one run shows them all
  int ambiguous = 0;
  for (int i = 0; i < 20; ++i) {
    const std::string& a = r.answers[static_cast<std::size_t>(2 * i + 1)];
    const algo::Pose2& t = truth[static_cast<std::size_t>(i)];
    const double dx = number(a, "map_x_mm") - t.x_mm;
    const double dy = number(a, "map_y_mm") - t.y_mm;
    const double dt = std::remainder(number(a, "map_theta_deg") - t.theta_rad * 180.0 / kPi, 360.0);
    const bool localized = has(a, "\"status\":\"localized\"");
    const bool right = localized && std::fabs(dx) <= 50.0 && std::fabs(dy) <= 50.0 && std::fabs(dt) <= 2.0 &&
                       number(a, "views") >= 3.0 && has(a, "\"views_planned\":8") &&
                       has(a, "\"degraded\":[]") &&
                       !has(a, "\"covariance\":[null");  // also after a hand-over
    if (!localized && has(a, "\"status\":\"ambiguous\"")) {
      ++ambiguous;
    } else if (!right) {
      char head[160];
      std::snprintf(head, sizeof head, "\nplace %d at (%.0f, %.0f, %.1f deg): ", i, t.x_mm, t.y_mm,
                    t.theta_rad * 180.0 / kPi);
      misses += head + a.substr(0, 400);
    }
    if (!right) continue;
    errors_mm.push_back(std::hypot(dx, dy));
    worst_deg = std::fmax(worst_deg, std::fabs(dt));
  }
  CHECK_TEXT(misses.empty(), misses.c_str());
  CHECK_TEXT(ambiguous <= max_ambiguous, (std::to_string(ambiguous) + " places answered ambiguous").c_str());
  std::sort(errors_mm.begin(), errors_mm.end());
  const std::string& health = r.answers[40];
  CHECK_TEXT(has(health, "\"allocations_after_boot\":0}"), health.c_str());
  CHECK_TEXT(has(health, ("\"localized\":" + std::to_string(20 - ambiguous)).c_str()), health.c_str());
  CHECK_TEXT(has(health, "\"loaded\":true"), health.c_str());
  CHECK(has(r.answers.back(), "\"status\":\"stopping\""));
  PlaceErrors e;
  e.median_mm = errors_mm[errors_mm.size() / 2];
  e.max_mm = errors_mm.back();
  e.worst_deg = worst_deg;
  e.ambiguous = ambiguous;
  return e;
}

std::string describe(const PlaceErrors& e) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "median %.1f mm, max %.1f mm, worst %.2f deg, %d ambiguous", e.median_mm,
                e.max_mm, e.worst_deg, e.ambiguous);
  return buf;
}

}  // namespace

TEST(FirmwareEndToEnd, TwentyPlacesOfTheHomeAreLocalizedFromCameraImagesWithoutHeapAfterBoot) {
  // The image path: frames through the V4L2 driver, PCA-SIFT and stereo depth in the service.
  // Every one of the 20 places answers `localized`. The hardest, (9143, 1973) by the living room's
  // east wall, is seen little by the living node's layout: its kitchen seed is handed over to the
  // living node (seed_handoff) and the samples of both nodes converge at one place (one_place).
  const PlaceErrors e = twenty_places(Camera::kRendered, 0);
  std::printf("\nfirmware e2e, rendered camera, 20 places: %s\n", describe(e).c_str());
  // The error is in the map frame, against the floor plan: it holds the map's own error (node poses
  // from the scan graph's pose graph, up to 25 mm and 0.12 deg off on the home). Measured: median
  // 20.1 mm, max 27.9 mm, worst 0.48 deg, with the sweep cut short (service_sweep.cpp) and without it
  // (the track branch, on the same maps); with the chain's node poses it was 13.0 mm. The errors fall in
  // two groups, about 4-16 mm (hall, bedrooms) and 20-28 mm (kitchen, living: the map's node error), and
  // the median of these 20 sits between them. Place by place the sweep cut short gives the whole
  // sweep's error within a few mm (paired over 100 random places: median difference 0.0 mm, p10 -2.1,
  // p90 +2.7; docs/firmware.md).
  CHECK_TEXT(e.median_mm < 23.0, describe(e).c_str());
  CHECK_TEXT(e.max_mm < 32.0, describe(e).c_str());
  CHECK_TEXT(e.worst_deg < 1.0, describe(e).c_str());
}

TEST(FirmwareEndToEnd, TwentyPlacesOfTheHomeAreLocalizedWithTheFeatureLevelCamera) {
  const PlaceErrors e = twenty_places(Camera::kFeatures, 0);
  std::printf("\nfirmware e2e, feature-level camera, 20 places: %s\n", describe(e).c_str());
  // Measured over these 20 places, in the map frame (see above): median 20.1 mm, max 27.9 mm, worst
  // 0.32 deg (with the chain's node poses and the whole sweep: median 13.7 mm, max 28.5 mm, 0.68 deg).
  CHECK_TEXT(e.median_mm < 23.0, describe(e).c_str());
  CHECK_TEXT(e.max_mm < 32.0, describe(e).c_str());
  CHECK_TEXT(e.worst_deg < 0.8, describe(e).c_str());
}

TEST(FirmwareEndToEnd, MalformedAndUnknownRequestsGetAnErrorAndTheServiceGoesOn) {
  const Run r = run_fw(home_map_path(), {"garbage", "{\"cmd\":\"dance\"}", "{\"cmd\":1}", "{\"x\":1}",
                                         "{\"cmd\":\"sim_place\",\"x_mm\":\"a\"}",
                                         "{\"cmd\":\"sim_place\",\"x_mm\":-5,\"y_mm\":0,\"theta_deg\":0}",
                                         std::string(5000, 'x'), kHealth, kStop});
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL(9, r.answers.size());
  CHECK_TEXT(has(r.answers[0], "malformed request: a request is one JSON object"), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[1], "unknown command: dance"), r.answers[1].c_str());
  CHECK_TEXT(has(r.answers[2], "no \\\"cmd\\\" string"), r.answers[2].c_str());
  CHECK_TEXT(has(r.answers[3], "no \\\"cmd\\\" string"), r.answers[3].c_str());
  CHECK_TEXT(has(r.answers[4], "needs numbers x_mm, y_mm and theta_deg"), r.answers[4].c_str());
  CHECK_TEXT(has(r.answers[5], "the pose is outside the world"), r.answers[5].c_str());
  CHECK_TEXT(has(r.answers[6], "request line too long"), r.answers[6].c_str());
  CHECK_TEXT(has(r.answers[7], "\"malformed\":4,\"unknown\":1"), r.answers[7].c_str());
  CHECK_TEXT(has(r.answers[7], "\"allocations_after_boot\":0}"), r.answers[7].c_str());
}

TEST(FirmwareEndToEnd, FaultsAreNamedInTheAnswerAndTheServiceRecovers) {
  const std::string living = place(6500.0, 1500.0, 30.0);
  const Run r =
      run_fw(home_map_path(), {living, "{\"cmd\":\"sim_fault\",\"fault\":\"reboot_pan_mid_sweep\"}",
                               // 2: a move fails, the drive comes back, the move is repeated (the
                               // whole sweep, so that the third move is one of a view)
                               "{\"cmd\":\"localize\",\"sweep\":\"full\"}",
                               kLocalize,  // 3: nothing to say
                               "{\"cmd\":\"sim_fault\",\"fault\":\"unplug_laser_back\"}",
                               kLocalize,  // 5: the front half scan only
                               "{\"cmd\":\"sim_fault\",\"fault\":\"replug_laser_back\"}",
                               kLocalize,  // 7: both lasers again
                               "{\"cmd\":\"sim_fault\",\"fault\":\"unplug_camera\"}",
                               kLocalize,  // 9: nothing to recognize
                               "{\"cmd\":\"sim_fault\",\"fault\":\"replug_camera\"}",
                               kLocalize,  // 11
                               "{\"cmd\":\"sim_fault\",\"fault\":\"no_such_fault\"}", kHealth, kStop});
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL(15, r.answers.size());
  const std::string& broken_sweep = r.answers[2];
  CHECK_TEXT(has(broken_sweep, "pan/tilt: a move failed during the sweep and was repeated"),
             broken_sweep.c_str());
  CHECK_TEXT(has(broken_sweep, "\"status\":\"localized\""), broken_sweep.c_str());
  CHECK_TEXT(has(broken_sweep, "\"views\":8"), broken_sweep.c_str());
  const std::string& recovered = r.answers[3];
  CHECK_TEXT(has(recovered, "\"status\":\"localized\""), recovered.c_str());
  CHECK_TEXT(has(recovered, "\"degraded\":[]"), recovered.c_str());
  const std::string& half_scan = r.answers[5];
  CHECK_TEXT(has(half_scan, "laser_back down: front half scan only"), half_scan.c_str());
  CHECK_TEXT(has(half_scan, "\"status\":\"localized\""), half_scan.c_str());
  CHECK_TEXT(std::fabs(number(half_scan, "map_x_mm") - 6500.0) < 50.0, half_scan.c_str());
  const std::string& replugged = r.answers[7];
  CHECK_TEXT(has(replugged, "\"degraded\":[]"), replugged.c_str());
  CHECK_TEXT(number(replugged, "scan_points") > number(half_scan, "scan_points") * 1.5, replugged.c_str());
  // The living room's layout is its own: the laser alone finds it (runner-up ratio 0.68 measured).
  const std::string& no_camera = r.answers[9];
  CHECK_TEXT(has(no_camera, "camera down: no camera features"), no_camera.c_str());
  CHECK_TEXT(has(no_camera, "laser-only global localization over all nodes"), no_camera.c_str());
  CHECK_TEXT(has(no_camera, "\"status\":\"localized\""), no_camera.c_str());
  CHECK_TEXT(std::fabs(number(no_camera, "map_x_mm") - 6500.0) < 50.0, no_camera.c_str());
  CHECK_TEXT(std::fabs(number(no_camera, "map_y_mm") - 1500.0) < 50.0, no_camera.c_str());
  CHECK_TEXT(number(no_camera, "runner_up_ratio") < 0.8, no_camera.c_str());
  CHECK_TEXT(has(r.answers[11], "\"status\":\"localized\""), r.answers[11].c_str());
  CHECK_TEXT(has(r.answers[12], "bad sim_fault: no_such_fault"), r.answers[12].c_str());
  CHECK_TEXT(has(r.answers[13], "\"reboots\":1"), r.answers[13].c_str());
  CHECK_TEXT(has(r.answers[13], "\"moves_repeated\":1"), r.answers[13].c_str());
  CHECK_TEXT(has(r.answers[13], "\"allocations_after_boot\":0}"), r.answers[13].c_str());
}

TEST(FirmwareEndToEnd, ACorruptMapIsReportedAndTheServiceStaysUp) {
  std::ifstream in(home_map_path(), std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes[bytes.size() / 2] ^= 0x5A;
  const std::string corrupt = home_map_path() + ".corrupt";
  std::ofstream(corrupt, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const Run r = run_fw(corrupt, {kHealth, kLocalize, kHealth, kStop});
  unlink(corrupt.c_str());
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL(4, r.answers.size());
  CHECK_TEXT(has(r.answers[0], "\"loaded\":false"), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[0], "CRC mismatch"), r.answers[0].c_str());
  CHECK_TEXT(has(r.answers[1], "\"status\":\"not_localized\""), r.answers[1].c_str());
  CHECK_TEXT(has(r.answers[1], "map image refused"), r.answers[1].c_str());
  CHECK_TEXT(!has(r.answers[1], "\"node\""), r.answers[1].c_str());  // not_localized names no place
  const Run missing = run_fw("/nonexistent/home.map", {kLocalize, kStop});
  LONGS_EQUAL(0, missing.exit_code);
  CHECK_TEXT(has(missing.answers[0], "No such file or directory"), missing.answers[0].c_str());
}

TEST(FirmwareEndToEnd, TheSocketChannelAnswersLikeStdio) {
#ifdef HYBRIDLOC_FW_BINARY
  char dir_tmpl[] = "/tmp/hybridloc-fw-sock-XXXXXX";
  CHECK(mkdtemp(dir_tmpl) != nullptr);
  const std::string sock = std::string(dir_tmpl) + "/fw.sock";
  const std::string cmd = std::string(HYBRIDLOC_FW_BINARY) + " --board sim --map " + home_map_path() +
                          " --sim-world home --socket " + sock + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  CHECK(p != nullptr);
  int fd = -1;
  for (int attempt = 0; attempt < 200 && fd < 0; ++attempt) {  // the service listens once booted
    fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
    if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      close(fd);
      fd = -1;
      usleep(25000);
    }
  }
  CHECK_TEXT(fd >= 0, "hybridloc-fw did not listen on its socket within 5 s");
  const std::string requests = place(1500.0, 1500.0, 20.0) + "\n" + kLocalize + "\n" + kStop + "\n";
  CHECK(write(fd, requests.data(), requests.size()) == static_cast<ssize_t>(requests.size()));
  std::string answers;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    answers.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  const int status = pclose(p);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  rmdir(dir_tmpl);
  CHECK_TEXT(has(answers, "\"status\":\"placed\""), answers.c_str());
  CHECK_TEXT(has(answers, "\"status\":\"localized\",\"reason\":\"\",\"node\":\"hall\""), answers.c_str());
  CHECK_TEXT(has(answers, "\"status\":\"stopping\""), answers.c_str());
#else
  FAIL("HYBRIDLOC_FW_BINARY is not defined");
#endif
}

TEST(FirmwareEndToEnd, WithoutTheCameraALookAlikeRoomIsAnsweredAmbiguous) {
  // Bedroom 1's layout is alike to another place's (the home has two such places): the laser alone
  // cannot tell them apart, and the answer says so instead of picking one.
  const Run r = run_fw(home_map_path(), {"{\"cmd\":\"sim_fault\",\"fault\":\"unplug_camera\"}",
                                         place(1300.0, 3500.0, 19.0), kLocalize, kStop});
  LONGS_EQUAL_TEXT(0, r.exit_code, r.errors.c_str());
  LONGS_EQUAL(4, r.answers.size());
  const std::string& a = r.answers[2];
  CHECK_TEXT(has(a, "\"status\":\"ambiguous\""), a.c_str());
  // Each place the grid search found gets a fine pose of its own (as after recognition): bedroom 2's
  // fits as well, and the answer names it.
  CHECK_TEXT(has(a, "another place's layout fits the scan as well"), a.c_str());
  CHECK_TEXT(has(a, "\"other_place\":\"bedroom2\""), a.c_str());
  CHECK_TEXT(number(a, "runner_up_ratio") > 0.9, a.c_str());
}
