// Objects decide between look-alike places (issue 9): in a generated office floor (offices of one size,
// twin monitors and binders in every office, a poster of its own in each), the default variant with
// the recognition evidence finds the right office; with it switched off (--fine-ablate
// object_evidence) the laser alone picks among look-alike offices.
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

double run_experiment3(const std::string& world, const std::string& out, bool ablate) {
  sim::ExperimentOptions opt;
  opt.world_path = world;
  opt.camera = sim::CameraMode::kFeatures;
  opt.positions = 40;
  if (ablate) opt.ablations.push_back("object_evidence");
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
  const double with = run_experiment3(path, base + "/with", false);
  const double without = run_experiment3(path, base + "/without", true);
  char what[96];
  std::snprintf(what, sizeof what, "correct node: %.3f with the objects' evidence, %.3f without", with,
                without);
  std::printf("\n%s\n", what);
  // Measured (40 positions): 0.875 with, 0.325 without.
  CHECK_TEXT(with >= 0.8, what);
  CHECK_TEXT(without <= 0.5, what);
  std::filesystem::remove_all(base);
}
