// Experiments on worlds where nothing can be recognized: the laser alone guesses, never localized; with
// that guess switched off nothing is measured, and the run says so and fails, its
// statistics are null and "no pose" instead of zeros, failures are counted by cause, and no
// robot is put at a place that is not free.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

// A 4 m x 3 m room with the home's two lasers and one node over the whole room; `extra` adds records.
std::string room_world(const std::string& extra) {
  return "world room 4000 3000\n"
         "laser 150 0 0 300 180 0.5 8000 10 0.01\n"
         "laser -150 0 180 300 180 0.5 8000 10 0.01\n"
         "obstacle south 2500 0 0 4000 0 4000 100 0 100\n"
         "obstacle north 2500 0 2900 4000 2900 4000 3000 0 3000\n"
         "obstacle west 2500 0 100 100 100 100 2900 0 2900\n"
         "obstacle east 2500 3900 100 4000 100 4000 2900 3900 2900\n"
         "obstacle table 750 1500 1000 2500 1000 2500 1800 1500 1800\n"
         "node room 800 800 0 region 0 0 4000 0 4000 3000 0 3000\n" +
         extra;
}

// The same room whose only node region lies under the table: no place in it is free.
std::string room_with_region_under_the_table(const std::string& extra) {
  std::string text = room_world(extra);
  const std::string node = "node room 800 800 0 region 0 0 4000 0 4000 3000 0 3000";
  return text.replace(text.find(node), node.size(),
                      "node room 2000 1400 0 region 1600 1100 2400 1100 2400 1700 1600 1700");
}

const char* const kPoster = "object P panel 2000 2890 1000 -90 1000 20 800 80 5";

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Outcome {
  bool ok = false;
  std::string error, log, json, report;
};

// The feature-level camera: these cases are about what the experiment driver reports (with the rendered
// camera a world without objects fails the same way, as "nothing observed": 52 s, checked by hand).
Outcome run_world(const std::string& world_text, const char* tag,
                  sim::CameraMode camera = sim::CameraMode::kFeatures,
                  const std::vector<std::string>& ablations = {}) {
  const std::string base = (std::filesystem::temp_directory_path() /
                            (std::string("hybridloc_nothing_") + tag + "_" + std::to_string(::getpid())))
                               .string();
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  {
    std::ofstream f(base + "/w.world");
    f << world_text;
  }
  sim::ExperimentOptions opt;
  opt.camera = camera;
  opt.world_path = base + "/w.world";
  opt.positions = 3;
  opt.out_dir = base + "/out";
  opt.ablations = ablations;
  std::ostringstream log;
  Outcome o;
  o.ok = sim::run_experiments(opt, log, &o.error);
  o.log = log.str();
  o.json = slurp(base + "/out/results.json");
  o.report = slurp(base + "/out/report.md");
  std::filesystem::remove_all(base);
  return o;
}

const char* const kNoCandidate = "no candidate node (no object recognized)";

void check_nothing_measured(const Outcome& o, const std::string& cause) {
  CHECK_FALSE_TEXT(o.ok, o.log.c_str());
  STRCMP_CONTAINS(("nothing measured: no position of experiment 3 got a pose (3 " + cause + ")").c_str(),
                  o.error.c_str());
  // The summary says there is no pose and counts the failures by cause; no "0.0 mm".
  STRCMP_CONTAINS("no pose at any position", o.log.c_str());
  STRCMP_CONTAINS(("failures: 3 " + cause).c_str(), o.log.c_str());
  CHECK_TEXT(o.log.find("median |error|") == std::string::npos, o.log.c_str());
  // results.json: statistics over no pose are null.
  STRCMP_CONTAINS("\"poses\": 0", o.json.c_str());
  STRCMP_CONTAINS("\"median_error\": null, \"mean_error\": null, \"p95_error\": null", o.json.c_str());
  STRCMP_CONTAINS(("\"failures\": {\"" + cause + "\": 3}").c_str(), o.json.c_str());
  STRCMP_CONTAINS("| no pose | no pose | no pose |", o.report.c_str());
  // Experiment 1 stands at a drawn free place and says why it got no pose.
  STRCMP_CONTAINS("experiment 1: no pose at world (", o.log.c_str());
  STRCMP_CONTAINS("recognition failed at every drawn place", o.log.c_str());
  CHECK_TEXT(o.log.find("at world (0 mm, 0 mm)") == std::string::npos, o.log.c_str());
}

}  // namespace

TEST_GROUP(ExperimentsNothingMeasured){};

// Without the laser's guess (--fine-ablate laser_guess) nothing recognized is nothing measured.
const std::vector<std::string> kNoLaserGuess{"laser_guess"};

TEST(ExperimentsNothingMeasured, AWorldWithoutObjectsFailsWithNoPoseInsteadOfZeroError) {
  check_nothing_measured(run_world(room_world(""), "noobj", sim::CameraMode::kFeatures, kNoLaserGuess),
                         kNoCandidate);
}

TEST(ExperimentsNothingMeasured, AWorldWhoseObjectsAreAllAbsentFailsWithNoPose) {
  check_nothing_measured(run_world(room_world(std::string(kPoster) + " absent\n"), "absent",
                                   sim::CameraMode::kFeatures, kNoLaserGuess),
                         kNoCandidate);
}

TEST(ExperimentsNothingMeasured, NothingRecognizedIsTheLaserAlonesGuessAndNeverLocalized) {
  // The default: the laser's best guess names the place, and the answer stays ambiguous.
  const Outcome o = run_world(room_world(""), "guess");
  CHECK_TEXT(o.ok, o.log.c_str());
  STRCMP_CONTAINS("\"poses\": 3", o.json.c_str());
  STRCMP_CONTAINS("\"localized_rate\": 0.0000,", o.json.c_str());
  STRCMP_CONTAINS("\"ambiguous_rate\": 1.0000,", o.json.c_str());
  STRCMP_CONTAINS("\"wrong_place_rate\": 0.0000,", o.json.c_str());
}

TEST(ExperimentsNothingMeasured, ABlindCameraLeavesTheLaserAloneAndNoWrongPlace) {
  // No scene feature: the laser alone over all nodes, as the firmware does (the room turned around
  // fits at most 80 % as well: its table is 100 mm off the centre).
  const Outcome o =
      run_world(room_world(std::string(kPoster) + "\ncamera detection_probability=0\n"), "blind");
  CHECK_TEXT(o.ok, o.log.c_str());
  STRCMP_CONTAINS("\"poses\": 3", o.json.c_str());
  STRCMP_CONTAINS("\"correct_node_rate\": 1.0000", o.json.c_str());
  STRCMP_CONTAINS("\"wrong_place_rate\": 0.0000,", o.json.c_str());
}

TEST(ExperimentsNothingMeasured, ARecognizableWorldStillLocalizes) {  // the same room, the poster seen
  const Outcome o = run_world(room_world(std::string(kPoster) + "\n"), "seen");
  CHECK_TRUE_TEXT(o.ok, o.error.c_str());
  STRCMP_CONTAINS("median |error| x ", o.log.c_str());
  CHECK_TEXT(o.json.find("\"poses\": 0") == std::string::npos, o.json.c_str());
}

TEST(ExperimentsNothingMeasured, ANodeRegionWithoutAFreePlaceIsAnErrorNotTheWorldCentre) {
  const std::string text = room_with_region_under_the_table("");
  const Outcome o = run_world(text + kPoster + "\n", "nofree");
  CHECK_FALSE(o.ok);
  STRCMP_CONTAINS("no free place to put the robot in world 'room': of 100000 uniform draws", o.error.c_str());
  STRCMP_CONTAINS("none of them inside a node region", o.error.c_str());
}

TEST(ExperimentsNothingMeasured, RandomFreePoseReportsFailureInsteadOfAFallback) {
  sim::World w;
  std::string error;
  CHECK_TRUE(sim::parse_world(room_with_region_under_the_table(""), "r", &w, &error));
  sim::Simulator s(w);
  algo::Rng rng(1);
  algo::Pose2 p{-1.0, -1.0, 0.0};
  CHECK_FALSE(sim::random_free_pose(s, rng, &p, &error));
  DOUBLES_EQUAL(-1.0, p.x_mm, 0.0);  // untouched: no made-up pose
  STRCMP_CONTAINS("none of them inside a node region", error.c_str());
}

TEST(ExperimentsNothingMeasured, AMapThatCannotBeBuiltNamesTheNodeAndTheReason) {
  std::string text = room_world(std::string(kPoster) + "\n");
  for (std::size_t at; (at = text.find("laser ")) != std::string::npos;)
    text.erase(at, text.find('\n', at) - at + 1);
  const Outcome o = run_world(text, "nolaser");
  CHECK_FALSE(o.ok);
  STRCMP_EQUAL(
      "map building failed: node 'room': its scan has no points (no laser, or no wall within range): "
      "empty input",
      o.error.c_str());
}

TEST(ExperimentsNothingMeasured, MoreLandmarksThanANodeHoldsNamesTheNodeTheLandmarkAndTheLimit) {
  std::string objects;  // 40 posters along the north wall, all seen from the node
  for (int i = 0; i < 40; ++i) {
    objects += "object O" + std::to_string(i) + " panel " + std::to_string(150 + i * 90) +
               " 2890 1000 -90 80 20 800 60 " + std::to_string(i + 1) + "\n";
  }
  std::string text = room_world(objects);
  const std::string node = "node room 800 800 0";
  text.replace(text.find(node), node.size(), "node room 2000 1950 0");  // clear of the table
  const Outcome o = run_world(text, "landmarks");
  CHECK_FALSE(o.ok);
  STRCMP_CONTAINS("map building failed: node 'room': landmark 'O", o.error.c_str());
  STRCMP_CONTAINS("33 landmarks at this node", o.error.c_str());
  STRCMP_CONTAINS("at most 32 landmarks a node", o.error.c_str());
  STRCMP_CONTAINS("fixed capacity exceeded", o.error.c_str());
}
