// The main job on a few positions: files written, the JSON fields the issue
// names, and the same output for the same seed (timings aside).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <unistd.h>

#include "hybridloc/sim/experiments.h"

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

// Drops the timing fields, which differ from run to run.
std::string without_timings(const std::string& json) {
  const std::string a =
      std::regex_replace(json, std::regex("\"localize_ms\": \\{[^}]*\\}"), "\"localize_ms\": {}");
  // experiment4's robot time is modelled plus the CPU time; its CPU time is measured.
  return std::regex_replace(a, std::regex("\"(robot|cpu)_ms_median\": [0-9.e+-]+"), "\"$1_ms_median\": 0");
}

bool run_main_job(const std::string& dir, std::uint64_t seed) {
  sim::ExperimentOptions opt;
  opt.seed = seed;
  opt.positions = 4;
  opt.camera = sim::CameraMode::kFeatures;  // seconds instead of a minute; rendered: RenderedCamera tests
  opt.out_dir = dir;
  std::ostringstream log;
  std::string error;
  const bool ok = sim::run_experiments(opt, log, &error);
  if (!ok) std::fprintf(stderr, "run_experiments: %s\n", error.c_str());
  return ok;
}

}  // namespace

TEST_GROUP(Experiments){};

TEST(Experiments, WritesTheReportTheJsonAndTheFiguresDeterministically) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("hybridloc_exp_test_" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(base);
  CHECK(run_main_job(base + "/a", 3));
  CHECK(run_main_job(base + "/b", 3));
  for (const char* f : {"report.md", "results.json", "world.svg", "fig8_scan_objects.svg", "fig9_samples.svg",
                        "fig12_estimates.svg", "fig12_errors.svg", "exp3_trials.csv", "exp4_trials.csv"}) {
    CHECK_TRUE(std::filesystem::file_size(base + "/a/" + f) > 100);
  }
  const std::string ja = slurp(base + "/a/results.json"), jb = slurp(base + "/b/results.json");
  for (const char* key : {"\"variant\"",
                          "\"experiment1\"",
                          "\"experiment2\"",
                          "\"experiment3\"",
                          "\"true_node\"",
                          "\"estimated_node\"",
                          "\"theta_deg\"",
                          "\"correct_node_rate\"",
                          "\"median_error\"",
                          "\"mean_error\"",
                          "\"p95_error\"",
                          "\"localize_ms\"",
                          "\"positions\": 4",
                          "\"localized_rate\"",
                          "\"ambiguous_rate\"",
                          "\"not_localized_rate\"",
                          "\"wrong_place_rate\"",
                          "\"experiment4\"",
                          "\"localized_right_rate_by_moves\"",
                          "\"moves_mean\"",
                          "\"robot_ms_median\"",
                          "\"cpu_ms_median\""}) {
    CHECK_TRUE(ja.find(key) != std::string::npos);
  }
  STRCMP_EQUAL(without_timings(ja).c_str(), without_timings(jb).c_str());
  std::filesystem::remove_all(base);
}

TEST(Experiments, AWrongPlaceIsALocalizedAnswerFarFromTheTruthInTheWorld) {
  sim::Trial t;
  t.truth_world = algo::Pose2{5000.0, 2000.0, 0.0};
  t.answer = algo::PlaceAnswer::kLocalized;
  t.estimate_world = algo::Pose2{5450.0, 2000.0, 0.17};  // 450 mm, 9.7 deg: right place
  CHECK_FALSE(t.wrong_place());
  t.estimate_world = algo::Pose2{5000.0, 2510.0, 0.0};  // 510 mm
  CHECK_TRUE(t.wrong_place());
  t.estimate_world = algo::Pose2{5000.0, 2000.0, 0.18};  // 10.3 deg
  CHECK_TRUE(t.wrong_place());
  t.answer = algo::PlaceAnswer::kAmbiguous;  // far, but it said it was not sure
  t.estimate_world = algo::Pose2{1000.0, 1000.0, 2.0};
  CHECK_FALSE(t.wrong_place());
}

TEST(Experiments, AMissingWorldFileIsAClearError) {
  sim::ExperimentOptions opt;
  opt.world_path = "/nonexistent/world.txt";
  opt.out_dir = (std::filesystem::temp_directory_path() / "hybridloc_exp_missing").string();
  std::ostringstream log;
  std::string error;
  CHECK_FALSE(sim::run_experiments(opt, log, &error));
  CHECK_TRUE(error.find("/nonexistent/world.txt") != std::string::npos);
}

TEST(Experiments, AMissingTexturesFolderIsAClearErrorOfTheRenderedCamera) {
  sim::ExperimentOptions opt;
  opt.camera = sim::CameraMode::kRendered;
  opt.textures_dir = "/nonexistent/textures";
  opt.out_dir = (std::filesystem::temp_directory_path() / "hybridloc_exp_no_textures").string();
  std::ostringstream log;
  std::string error;
  CHECK_FALSE(sim::run_experiments(opt, log, &error));
  STRCMP_CONTAINS("world 'home': object A: texture 'butterfly.jpg': /nonexistent/textures/butterfly.jpg",
                  error.c_str());
  std::filesystem::remove_all(opt.out_dir);
}
