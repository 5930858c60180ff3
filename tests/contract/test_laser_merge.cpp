// Contract: two Lms2xxScanner drivers on two simulated LMS2xx units (front and back) whose ranges come
// from ray casting in the home world; ScanMerger turns their scans into the robot's 360° scan, which
// must match the simulator's own noise-free merged scan.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/lms2xx_scanner.h"
#include "hybridloc/hal/scan_merger.h"
#include "hybridloc/hal/termios_serial_port.h"
#include "hybridloc/sim/sim_lms2xx.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

constexpr int kUnits = 2;
constexpr std::uint32_t kScanTimeoutMs = 2000;

MonotonicClock g_clock;
std::optional<sim::Simulator> g_world_sim;
std::optional<sim::SimLms2xx> g_units[kUnits];
std::optional<TermiosSerialPort> g_ports[kUnits];
std::optional<Lms2xxScanner> g_scanners[kUnits];
LaserScan g_scans[kUnits];
MergedScan g_merged;
std::string g_dir;
std::string g_links[kUnits];

}  // namespace

TEST_GROUP(LaserMergeContract){void setup() override{char tmpl[] = "/tmp/hybridloc-lms-XXXXXX";
CHECK(mkdtemp(tmpl) != nullptr);
g_dir = tmpl;
}
void teardown() override {
  for (int u = 0; u < kUnits; ++u) {
    g_scanners[u].reset();
    g_ports[u].reset();
    g_units[u].reset();
    std::string().swap(g_links[u]);
  }
  g_world_sim.reset();
  ::rmdir(g_dir.c_str());
  std::string().swap(g_dir);
}
}
;

TEST(LaserMergeContract, TwoSimulatedUnitsMergeIntoTheSimulatorsScan) {
  sim::World world = sim::builtin_home();
  for (sim::LaserSpec& l : world.lasers) {
    l.noise_sigma_mm = 0.0;
    l.spurious_rate = 0.0;
  }
  LONGS_EQUAL(kUnits, world.lasers.size());
  g_world_sim.emplace(world);
  const algo::Pose2 robot{1500.0, 1500.0, 0.3};  // in the hall
  CHECK(g_world_sim->is_free(sim::Vec2{robot.x_mm, robot.y_mm}, 300.0));

  ScanMergerConfig merge_config;
  for (int u = 0; u < kUnits; ++u) {
    const algo::Pose2& m = world.lasers[u].mount;
    merge_config.mounts[u] = LaserMount{m.x_mm, m.y_mm, m.theta_rad};
    g_links[u] = g_dir + "/ttyLMS" + std::to_string(u);
    sim::SimLms2xxConfig c;
    c.link_path = g_links[u];
    c.scan_period_us = 5000;
    c.ranges = sim::simulator_range_source(*g_world_sim, robot, m);
    g_units[u].emplace(c);
    g_units[u]->limit_scans(0);  // quiet until both drivers are up
    LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(g_units[u]->start()));
    Lms2xxConfig lc;
    lc.path = g_links[u].c_str();
    lc.reply_timeout_ms = 200;
    g_ports[u].emplace();
    g_scanners[u].emplace(*g_ports[u], g_clock, lc);
    LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(g_scanners[u]->start()));
  }
  for (int u = 0; u < kUnits; ++u) g_units[u]->limit_scans(1);
  for (int u = 0; u < kUnits; ++u) {
    LONGS_EQUAL(static_cast<int>(Status::kOk),
                static_cast<int>(g_scanners[u]->read_scan(&g_scans[u], kScanTimeoutMs)));
  }
  ScanMerger merger(merge_config);
  LONGS_EQUAL(static_cast<int>(Status::kOk),
              static_cast<int>(merger.merge(g_scans[0], g_scans[1], &g_merged)));
  CHECK(g_merged.stamp_us ==
        (g_scans[0].stamp_us > g_scans[1].stamp_us ? g_scans[0].stamp_us : g_scans[1].stamp_us));

  algo::Rng rng(1);
  const std::vector<algo::Point2> expected = g_world_sim->scan(robot, rng);  // front beams, then back
  CHECK(expected.size() > 400);
  LONGS_EQUAL(expected.size(), g_merged.points.size());
  bool both_units = false;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    DOUBLES_EQUAL(expected[i].x_mm, g_merged.points[i].x_mm, 1.0);  // ranges travel in whole mm
    DOUBLES_EQUAL(expected[i].y_mm, g_merged.points[i].y_mm, 1.0);
    both_units = both_units || g_merged.points[i].unit == 1;
  }
  CHECK(both_units);
}
