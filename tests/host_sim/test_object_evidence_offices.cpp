// Objects decide between look-alike places (issue 9): in a generated office floor (offices of one size,
// twin monitors and binders in every office, a poster of its own in each), the default variant with
// the recognition evidence finds the right office, by the filter's per-node factors (object_evidence)
// or by the choice after the filter (object_choice), each alone; with both switched off
// (--fine-ablate object_evidence --fine-ablate object_choice) the laser alone picks among look-alike
// offices.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/world.h"
#include "hybridloc/sim/world_generator.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

// experiment 3's correct_node_rate of the leading (default) variant in results.json.
double correct_node_rate(const std::string& dir) {
  std::ifstream f(dir + "/results.json");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string j = ss.str();
  const std::size_t e3 = j.find("\"experiment3\"");
  const std::size_t at = j.find("\"correct_node_rate\": ", e3);
  if (e3 == std::string::npos || at == std::string::npos) return -1.0;
  return std::strtod(j.c_str() + at + 21, nullptr);
}

double run_experiment3(const std::string& world, const std::string& out,
                       std::initializer_list<const char*> ablate) {
  sim::ExperimentOptions opt;
  opt.world_path = world;
  opt.camera = sim::CameraMode::kFeatures;
  opt.positions = 40;
  for (const char* a : ablate) opt.ablations.push_back(a);
  opt.scene_changes = false;  // the scenes as mapped: the objects' evidence alone is what differs
  opt.out_dir = out;
  std::ostringstream log;
  std::string error;
  CHECK_TEXT(sim::run_experiments(opt, log, &error), error.c_str());
  return correct_node_rate(out);
}

}  // namespace

TEST_GROUP(ObjectEvidenceOffices){};

TEST(ObjectEvidenceOffices, TheRecognizedPosterDecidesWhichLookAlikeOfficeTheRobotIsIn) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("hybridloc_offices_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(base);
  sim::GeneratorOptions g;
  g.kind = sim::WorldKind::kOffice;
  g.seed = 1;
  sim::World world;
  std::string error;
  CHECK_TEXT(sim::generate_world(g, &world, &error), error.c_str());
  const std::string path = base + "/office1.world";
  std::ofstream(path) << sim::format_world(world);
  const double with = run_experiment3(path, base + "/with", {});
  const double factors_only = run_experiment3(path, base + "/factors", {"object_choice"});
  const double choice_only = run_experiment3(path, base + "/choice", {"object_evidence"});
  const double without = run_experiment3(path, base + "/without", {"object_evidence", "object_choice"});
  char what[160];
  std::snprintf(what, sizeof what,
                "correct node: %.3f with the objects, %.3f by the filter's factors alone, %.3f by the choice "
                "alone, %.3f without",
                with, factors_only, choice_only, without);
  std::printf("\n%s\n", what);
  // Measured (40 positions): 0.975 with, 0.925 by either alone, 0.300 without.
  CHECK_TEXT(with >= 0.95, what);
  CHECK_TEXT(factors_only >= 0.9, what);
  CHECK_TEXT(choice_only >= 0.9, what);
  CHECK_TEXT(without <= 0.4, what);
  std::filesystem::remove_all(base);
}
