// Experiment 5 (experiment5.h) in the home with the feature-level camera: results.json carries the
// keys issue 21 names, and the figures stay near what was measured with this tree (4 walks of 50 m:
// p95 10.8 mm / 0.22 deg, no wrong place, 27 kidnappings all lost within 5 scans, 27 relocalized).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/sim/experiment5.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST_GROUP(Experiment5){};

TEST(Experiment5, ResultsJsonHasTheTrackingKeys) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("hybridloc_exp5_test_" + std::to_string(::getpid())))
          .string();
  sim::ExperimentOptions opt;
  opt.positions = 2;
  opt.camera = sim::CameraMode::kFeatures;
  opt.out_dir = dir;
  std::ostringstream log;
  std::string error;
  CHECK_TEXT(sim::run_experiments(opt, log, &error), error.c_str());
  const std::string j = slurp(dir + "/results.json");
  for (const char* key :
       {"\"experiment5\": {", "\"p95_error_mm\"", "\"p95_error_deg\"", "\"wrong_place_rate\"",
        "\"lost_within_5_scans_rate\"", "\"relocalized_rate\"", "\"kidnaps\""}) {
    CHECK_TEXT(j.find(key) != std::string::npos, key);
  }
  CHECK(log.str().find("experiment 5 (tracking)") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Experiment5, TheHomeIsTrackedWithinCentimetresAndEveryKidnappingIsLost) {
  const sim::Simulator simulator(sim::builtin_home());
  static algo::Map map;
  static algo::Localizer localizer;
  static algo::Observation obs;
  sim::MapBuildOptions mo;
  sim::MapBuildReport report;
  CHECK(sim::build_map(simulator, mo, &map, &report) == Status::kOk);
  algo::LocalizerConfig cfg;
  sim::Experiment5Options o;
  const sim::Experiment5Result r = sim::run_experiment5(
      simulator, map, localizer, obs, cfg,
      [&](const algo::Pose2& p, algo::Rng& rng, algo::Observation* out) {
        return simulator.observe(p, rng, out);
      },
      o);
  std::printf("\n%s\n", sim::experiment5_summary(r).c_str());
  LONGS_EQUAL(4, r.walks);
  CHECK(r.walked_mm >= 4 * 50000.0);
  CHECK(r.kidnaps >= 10);
  CHECK(r.p95_error_mm < 20.0);
  CHECK(r.p95_error_deg < 0.5);
  LONGS_EQUAL(0, r.wrong_scans);
  LONGS_EQUAL(r.kidnaps, r.lost_within_5);
  CHECK(r.lost_scans_max <= 5);
  LONGS_EQUAL(0, r.false_lost);
  CHECK(r.relocalized_rate() >= 0.85);
}

TEST(Experiment5, NothingTrackedIsNullNotZero) {
  // No statistic over nothing (docs/bad-input.md): with no tracked scan and no kidnapping, the figures
  // are null and the summary says nothing was tracked.
  sim::Experiment5Result r;
  r.walks = 4;
  const std::string j = sim::experiment5_json(r);
  CHECK_TEXT(j.find("\"p95_error_mm\": null") != std::string::npos, j.c_str());
  CHECK_TEXT(j.find("\"wrong_place_rate\": null") != std::string::npos, j.c_str());
  CHECK_TEXT(j.find("\"lost_within_5_scans_rate\": null") != std::string::npos, j.c_str());
  CHECK_TEXT(j.find("\"relocalized_rate\": null") != std::string::npos, j.c_str());
  CHECK(sim::experiment5_summary(r).find("nothing tracked") != std::string::npos);
  r.tracked_scans = 10;
  r.p95_error_mm = 12.5;
  CHECK(sim::experiment5_json(r).find("\"p95_error_mm\": 12.50") != std::string::npos);
}
