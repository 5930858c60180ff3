// End to end: the sweep of a localization (firmware/src/service_sweep.cpp) through the built
// hybridloc-fw with the sim board in the built-in home. A decisive scene stops the sweep early (fewer
// views, less of the robot's time) and answers as the whole sweep does; a scene that stays ambiguous
// takes the whole sweep; `"sweep":"full"` is the sweep as it was (every direction, 8.1 s of the
// board's clock); every answer reports robot_ms and cpu_ms apart.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"
#include "hybridloc/sim/world_generator.h"
#include "home_map_file.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace {

// A generated world and its feature-level map in temporary files (removed by the caller).
struct WorldFiles {
  std::string world;
  std::string map;
};

hybridloc::algo::Map g_generated_map;  // megabytes: static

WorldFiles generated_world(hybridloc::sim::WorldKind kind, std::uint64_t seed) {
  using namespace hybridloc;
  sim::GeneratorOptions g;
  g.kind = kind;
  g.seed = seed;
  sim::World world;
  std::string error;
  CHECK_TEXT(sim::generate_world(g, &world, &error), error.c_str());
  WorldFiles f;
  char world_tmpl[] = "/tmp/hybridloc-fw-sweep-world-XXXXXX";
  const int world_fd = mkstemp(world_tmpl);
  CHECK(world_fd >= 0);
  close(world_fd);
  f.world = world_tmpl;
  std::ofstream(f.world) << sim::format_world(world);
  const sim::Simulator simulator(world);
  CHECK(sim::build_map(simulator, sim::MapBuildOptions(), &g_generated_map) == Status::kOk);
  std::vector<std::uint8_t> bytes(algo::map_image_bytes(g_generated_map));
  std::size_t written = 0;
  CHECK(algo::encode_map_image(g_generated_map, Span<std::uint8_t>(bytes.data(), bytes.size()), &written) ==
        Status::kOk);
  char map_tmpl[] = "/tmp/hybridloc-fw-sweep-map-XXXXXX";
  const int map_fd = mkstemp(map_tmpl);
  CHECK(map_fd >= 0);
  CHECK(write(map_fd, bytes.data(), written) == static_cast<ssize_t>(written));
  close(map_fd);
  f.map = map_tmpl;
  return f;
}

// The answers of hybridloc-fw (sim board, the home unless `world`, the feature-level camera unless
// `rendered`) to `requests`, one line each.
std::vector<std::string> fw_answers(const std::vector<std::string>& requests, bool rendered = false,
                                    const WorldFiles* world = nullptr) {
  std::vector<std::string> answers;
#ifdef HYBRIDLOC_FW_BINARY
  char in_tmpl[] = "/tmp/hybridloc-fw-sweep-XXXXXX";
  const int in_fd = mkstemp(in_tmpl);
  CHECK(in_fd >= 0);
  std::string text;
  for (const std::string& q : requests) text += q + "\n";
  CHECK(write(in_fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  close(in_fd);
  const std::string map =
      world != nullptr ? world->map
                       : hybridloc::test::home_map_file(rendered ? hybridloc::test::HomeMapCamera::kRendered
                                                                 : hybridloc::test::HomeMapCamera::kFeatures);
  const std::string cmd = std::string(HYBRIDLOC_FW_BINARY) + " --board sim --map " + map + " --sim-world " +
                          (world != nullptr ? world->world : "home") + " --sim-camera " +
                          (rendered ? "rendered" : "features") + " --stdio < " + in_tmpl + " 2>/dev/null";
  int exit_code = -1;
  answers = hybridloc::test::run_lines(cmd, &exit_code);
  unlink(in_tmpl);
  LONGS_EQUAL(0, exit_code);
  LONGS_EQUAL(requests.size(), answers.size());
#else
  (void)requests;
  (void)rendered;
  (void)world;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return answers;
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

const char* kFast = "{\"cmd\":\"localize\"}";
const char* kFull = "{\"cmd\":\"localize\",\"sweep\":\"full\"}";
const char* kHealth = "{\"cmd\":\"health\"}";

// Within 50 mm and 2 deg of the truth in the map frame (= the world frame of the home).
bool right(const std::string& a, double x_mm, double y_mm, double theta_deg) {
  return has(a, "\"status\":\"localized\"") && std::fabs(number(a, "map_x_mm") - x_mm) <= 50.0 &&
         std::fabs(number(a, "map_y_mm") - y_mm) <= 50.0 &&
         std::fabs(std::remainder(number(a, "map_theta_deg") - theta_deg, 360.0)) <= 2.0;
}

}  // namespace

TEST_GROUP(FirmwareSweep){};

TEST(FirmwareSweep, ADecisiveSceneStopsEarlyAndAnswersAsTheWholeSweep) {
  // The living room by its sofa: its objects are its own.
  const std::vector<std::string> a =
      fw_answers({place(6500.0, 1500.0, 30.0), kFull, kFast, kFast, kHealth, "{\"cmd\":\"stop\"}"});
  const std::string& full = a[1];
  CHECK_TEXT(right(full, 6500.0, 1500.0, 30.0), full.c_str());
  CHECK_TEXT(has(full, "\"views\":8,\"views_planned\":8,\"stopped_early\":false"), full.c_str());
  // The old sweep: 8 moves (one across the whole turn) and settles on the board's clock. Measured 7490 ms
  // from the mount's home (8100 ms from where the old sweep ends, -45 deg), as before the sweep was cut.
  DOUBLES_EQUAL_TEXT(7490.0, number(full, "robot_ms"), 300.0, full.c_str());
  for (int i = 2; i <= 3; ++i) {
    const std::string& fast = a[static_cast<std::size_t>(i)];
    CHECK_TEXT(right(fast, 6500.0, 1500.0, 30.0), fast.c_str());
    CHECK_TEXT(has(fast, "\"views_planned\":8,\"stopped_early\":true"), fast.c_str());
    // Two answers in a row agree after three views. Measured: 3 views in 1436 ms after the old sweep
    // (the mount stands at -45 deg, a direction: two moves of 45 deg, each about 0.62 s and a 0.1 s
    // settle), then 4 views in 2154 ms (one more move).
    CHECK_TEXT(number(fast, "views") >= 3.0 && number(fast, "views") <= 4.0, fast.c_str());
    CHECK_TEXT(number(fast, "robot_ms") > 1000.0 && number(fast, "robot_ms") < 2500.0, fast.c_str());
    CHECK_TEXT(number(fast, "robot_ms") < 0.35 * number(full, "robot_ms"), fast.c_str());
    // The CPU time is the service's own, apart from the robot's time.
    CHECK_TEXT(number(fast, "cpu_ms") >= 0.0 && number(fast, "cpu_ms") < number(fast, "robot_ms"),
               fast.c_str());
    DOUBLES_EQUAL_TEXT(number(fast, "ms"), number(fast, "robot_ms"), 0.05, fast.c_str());
  }
  CHECK_TEXT(has(a[4], "\"allocations_after_boot\":0}"), a[4].c_str());
}

TEST(FirmwareSweep, ABadSweepIsRefused) {
  const std::vector<std::string> a =
      fw_answers({"{\"cmd\":\"localize\",\"sweep\":\"slow\"}", kHealth, "{\"cmd\":\"stop\"}"});
  CHECK_TEXT(has(a[0], "bad localize: \\\"sweep\\\" must be \\\"fast\\\" or \\\"full\\\""), a[0].c_str());
  CHECK_TEXT(has(a[1], "\"localizations\":0"), a[1].c_str());
}

TEST(FirmwareSweep, AnAmbiguousSceneTakesTheWholeSweep) {
  // Apartment 4244 (hybridloc-sim generate --kind apartment --seed 4244): at (907, 3485) no object is
  // recognized well enough for a pose, and the laser's best guess stays ambiguous: every direction is
  // looked at, as in the old sweep. Beside it, a decisive place of the same world stops early.
  const WorldFiles w = generated_world(hybridloc::sim::WorldKind::kApartment, 4244);
  const std::vector<std::string> a =
      fw_answers({place(907.1, 3484.7, 121.71), kFast, kFull, place(7647.2, 2130.7, -157.15), kFast, kHealth,
                  "{\"cmd\":\"stop\"}"},
                 false, &w);
  unlink(w.world.c_str());
  unlink(w.map.c_str());
  const std::string& fast = a[1];
  const std::string& full = a[2];
  CHECK_TEXT(has(fast, "\"status\":\"ambiguous\""), fast.c_str());
  CHECK_TEXT(has(fast, "\"views\":8,\"views_planned\":8,\"stopped_early\":false"), fast.c_str());
  CHECK_TEXT(has(full, "\"status\":\"ambiguous\""), full.c_str());
  // The ordered sweep turns less than the old one: measured 6204 ms from the mount's home (0, 45, 90,
  // 135 deg, then -45 ... -180 deg), the old sweep 9278 ms from where it ended (-180 deg). The answers on
  // the views so far take no laser-alone search: measured 261 ms of CPU (the old sweep 279 ms).
  DOUBLES_EQUAL_TEXT(6204.0, number(fast, "robot_ms"), 300.0, fast.c_str());
  CHECK_TEXT(number(fast, "robot_ms") < number(full, "robot_ms"), (fast + "\nfull: " + full).c_str());
  CHECK_TEXT(number(fast, "cpu_ms") < 3.0 * number(full, "cpu_ms"), (fast + "\nfull: " + full).c_str());
  const std::string& decisive = a[4];
  CHECK_TEXT(has(decisive, "\"status\":\"localized\""), decisive.c_str());
  CHECK_TEXT(has(decisive, "\"stopped_early\":true"), decisive.c_str());
  // Measured: 3 views, 1436 ms.
  CHECK_TEXT(number(decisive, "views") <= 4.0, decisive.c_str());
  CHECK_TEXT(number(decisive, "robot_ms") < 2500.0, decisive.c_str());
  CHECK_TEXT(has(a[5], "\"allocations_after_boot\":0}"), a[5].c_str());
}
