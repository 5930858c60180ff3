// End to end, issue 21 item 2: the built hybridloc-fw with the sim board (feature-level camera) on the
// home's map: localize, then `track` while the robot is moved by sim_place in small steps (the sim
// board's odometry follows it with the mapper's drift), a kidnapping (carried away, the request says
// it did not move) answered `lost` within 5 scans, `localize` again, and no heap after boot.
#include <stdio.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"
#include "home_map_file.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

std::vector<std::string> run_track_fw(const std::vector<std::string>& requests, int* exit_code) {
  std::vector<std::string> answers;
#ifdef HYBRIDLOC_FW_BINARY
  char in_tmpl[] = "/tmp/hybridloc-fw-track-XXXXXX";
  const int in_fd = mkstemp(in_tmpl);
  std::string text;
  for (const std::string& q : requests) text += q + "\n";
  CHECK(write(in_fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  close(in_fd);
  const std::string map = test::home_map_file(test::HomeMapCamera::kFeatures);
  const std::string cmd = "timeout 300 " + std::string(HYBRIDLOC_FW_BINARY) + " --board sim --map " + map +
                          " --sim-world home --sim-camera features --stdio < " + in_tmpl + " 2>/dev/null";
  answers = test::run_lines(cmd, exit_code);
  unlink(in_tmpl);
#else
  (void)requests;
  (void)exit_code;
  FAIL("HYBRIDLOC_FW_BINARY is not defined: the end-to-end test cannot find hybridloc-fw");
#endif
  return answers;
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

std::string place(double x_mm, double y_mm, double theta_deg) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"cmd\":\"sim_place\",\"x_mm\":%.1f,\"y_mm\":%.1f,\"theta_deg\":%.2f}",
                x_mm, y_mm, theta_deg);
  return buf;
}

struct Truth {
  double x_mm, y_mm, theta_deg;
};

}  // namespace

TEST_GROUP(FirmwareTrackEndToEnd){};

TEST(FirmwareTrackEndToEnd, TrackAfterLocalizedLostAfterAKidnappingThenLocalizeAgain) {
  // A free place of the home, localized, then driven 2 m in 100 mm steps turning 1 deg a step, on a
  // path free all along (the first drawn place that has one).
  const sim::Simulator simulator(sim::builtin_home());
  algo::Rng rng(2112);
  std::string why;
  Truth start{0.0, 0.0, 0.0};
  std::vector<Truth> truth;
  for (int attempt = 0; attempt < 200 && truth.size() < 20; ++attempt) {
    algo::Pose2 p;
    CHECK_TEXT(sim::random_free_pose(simulator, rng, &p, &why), why.c_str());
    start = Truth{p.x_mm, p.y_mm, p.theta_rad * 180.0 / M_PI};
    truth.clear();
    Truth t = start;
    for (int k = 0; k < 20; ++k) {
      t.x_mm += 100.0 * std::cos(t.theta_deg * M_PI / 180.0);
      t.y_mm += 100.0 * std::sin(t.theta_deg * M_PI / 180.0);
      t.theta_deg += 1.0;
      if (!simulator.is_free(sim::Vec2{t.x_mm, t.y_mm}, 400.0)) break;
      truth.push_back(t);
    }
  }
  LONGS_EQUAL(20, truth.size());
  std::vector<std::string> q;
  q.push_back("{\"cmd\":\"track\"}");  // before any answer: refused
  q.push_back(place(start.x_mm, start.y_mm, start.theta_deg));
  q.push_back("{\"cmd\":\"localize\"}");
  for (const Truth& t : truth) {
    q.push_back(place(t.x_mm, t.y_mm, t.theta_deg));
    q.push_back("{\"cmd\":\"track\"}");
  }
  // Kidnapped: carried at least 2 m away to a free place, the request says the robot did not move.
  algo::Pose2 carried;
  do {
    CHECK_TEXT(sim::random_free_pose(simulator, rng, &carried, &why), why.c_str());
  } while (std::hypot(carried.x_mm - truth.back().x_mm, carried.y_mm - truth.back().y_mm) < 2000.0);
  q.push_back(place(carried.x_mm, carried.y_mm, carried.theta_rad * 180.0 / M_PI));
  for (int k = 0; k < 5; ++k) q.push_back("{\"cmd\":\"track\",\"dx_mm\":0,\"dy_mm\":0,\"dtheta_deg\":0}");
  q.push_back("{\"cmd\":\"localize\"}");
  q.push_back("{\"cmd\":\"track\",\"dx_mm\":0,\"dy_mm\":0}");  // a partial motion: refused
  q.push_back("{\"cmd\":\"health\"}");
  q.push_back("{\"cmd\":\"stop\"}");
  int exit_code = -1;
  const std::vector<std::string> a = run_track_fw(q, &exit_code);
  LONGS_EQUAL(0, exit_code);
  LONGS_EQUAL(q.size(), a.size());
  CHECK_TEXT(has(a[0], "\"status\":\"error\"") && has(a[0], "not tracking"), a[0].c_str());
  CHECK_TEXT(has(a[2], "\"status\":\"localized\""), a[2].c_str());
  for (std::size_t k = 0; k < truth.size(); ++k)
    CHECK_TEXT(has(a[3 + 2 * k], "\"placed\""), a[3 + 2 * k].c_str());
  double worst_mm = 0.0, worst_deg = 0.0;
  for (int k = 0; k < 20; ++k) {
    const std::string& r = a[4 + 2 * k];
    CHECK_TEXT(has(r, "\"status\":\"tracking\""), r.c_str());
    CHECK_TEXT(has(r, "\"source\":\"board\""), r.c_str());
    const double e = std::hypot(number(r, "map_x_mm") - truth[k].x_mm, number(r, "map_y_mm") - truth[k].y_mm);
    const double d = std::fabs(std::remainder(number(r, "map_theta_deg") - truth[k].theta_deg, 360.0));
    worst_mm = std::fmax(worst_mm, e);
    worst_deg = std::fmax(worst_deg, d);
    CHECK_TEXT(number(r, "fit") > 0.5, r.c_str());
  }
  std::printf("\ntrack e2e: 20 steps, worst error %.1f mm, %.2f deg\n", worst_mm, worst_deg);
  CHECK(worst_mm < 25.0);  // measured 8.0 mm, 0.15 deg
  CHECK(worst_deg < 0.5);
  const std::size_t kidnap = 3 + 2 * 20;  // the kidnapping's sim_place
  CHECK_TEXT(has(a[kidnap], "\"placed\""), a[kidnap].c_str());
  int lost_at = 0;
  for (int k = 0; k < 5; ++k) {
    if (lost_at == 0 && has(a[kidnap + 1 + k], "\"status\":\"lost\"")) lost_at = k + 1;
  }
  std::printf("track e2e: kidnapped %.0f mm away, lost at the %d. track\n",
              std::hypot(carried.x_mm - truth.back().x_mm, carried.y_mm - truth.back().y_mm), lost_at);
  CHECK_TEXT(lost_at >= 1 && lost_at <= 5, a[kidnap + 3].c_str());
  CHECK_TEXT(has(a[kidnap + 5], "\"status\":\"lost\"") && has(a[kidnap + 5], "send localize"),
             a[kidnap + 5].c_str());
  CHECK_TEXT(has(a[kidnap + 6], "\"status\":\"localized\""), a[kidnap + 6].c_str());
  CHECK_TEXT(has(a[kidnap + 7], "needs all three numbers"), a[kidnap + 7].c_str());
  const std::string& health = a[kidnap + 8];
  CHECK_TEXT(has(health, "\"allocations_after_boot\":0"), health.c_str());
  CHECK_TEXT(number(health, "track_updates") >= 20 + lost_at, health.c_str());
  LONGS_EQUAL(1, static_cast<long>(number(health, "track_lost")));
}
