// `hybridloc-sim walk` and `hybridloc-sim label-truth` end to end: the built binary writes the plan's
// requests and a labels file the labels reader takes; bad options are usage errors, a recording of
// another world is refused.
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/walk_requests.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

using Run = hybridloc::test::ToolRun;

Run run_sim(const std::string& args) {
#ifdef HYBRIDLOC_SIM_BINARY
  return hybridloc::test::run_tool(HYBRIDLOC_SIM_BINARY, args);
#else
  (void)args;
  FAIL("HYBRIDLOC_SIM_BINARY is not defined: the end-to-end test cannot find hybridloc-sim");
  return Run();
#endif
}

// A scratch directory for this test binary's run (a plain buffer: no leak to the checker).
std::string dir() {
  static char d[64] = {};
  if (d[0] == '\0') {
    char tmpl[] = "/tmp/hybridloc_walk_e2e_XXXXXX";
    const char* made = mkdtemp(tmpl);
    std::snprintf(d, sizeof d, "%s", made != nullptr ? made : "/tmp");
  }
  return d;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_GROUP(WalkCommands){};

TEST(WalkCommands, TheWalkIsThePlansRequestsAndLabelTruthLabelsARecording) {
  const std::string walk = dir() + "/walk.jsonl";
  const Run w = run_sim("walk --builtin home --out " + walk + " --path home-walk.mcap");
  LONGS_EQUAL_TEXT(0, w.exit_code, w.output.c_str());
  CHECK_TEXT(w.output.find("5 nodes, 0 stations, 26 waypoints") != std::string::npos, w.output.c_str());
  const Simulator home(builtin_home());
  WalkPlan plan;
  CHECK(plan_mapping_walk(home, MapperWalkOptions{}, &plan) == Status::kOk);
  STRCMP_EQUAL(walk_requests(home.world(), plan, "home-walk.mcap").c_str(), read_all(walk).c_str());

  const std::string rec = dir() + "/home.rec", labels = dir() + "/labels.json";
  const Run r = run_sim("record --builtin home --camera features --out " + rec);
  LONGS_EQUAL_TEXT(0, r.exit_code, r.output.c_str());
  const Run l = run_sim("label-truth --builtin home --recording " + rec + " --out " + labels);
  LONGS_EQUAL_TEXT(0, l.exit_code, l.output.c_str());
  CHECK_TEXT(l.output.find("5 nodes, 40 views") != std::string::npos, l.output.c_str());
  mapping::Labels parsed;
  std::string error;
  CHECK_TRUE_TEXT(mapping::load_labels(labels, &parsed, &error), error.c_str());
  CHECK_TRUE(parsed.has_origin);
  LONGS_EQUAL(5, parsed.nodes.size());
  LONGS_EQUAL(8, parsed.nodes[0].views.size());
}

TEST(WalkCommands, BadOptionsAreUsageErrorsAndAnotherWorldsRecordingIsRefused) {
  LONGS_EQUAL(2, run_sim("walk --builtin home").exit_code);
  LONGS_EQUAL(2, run_sim("walk --builtin castle --out " + dir() + "/x.jsonl").exit_code);
  LONGS_EQUAL(2, run_sim("walk --builtin home --seed -1 --out " + dir() + "/x.jsonl").exit_code);
  LONGS_EQUAL(2, run_sim("label-truth --builtin home --out " + dir() + "/x.json").exit_code);
  const Run missing =
      run_sim("label-truth --builtin home --recording " + dir() + "/none.mcap --out " + dir() + "/x.json");
  LONGS_EQUAL_TEXT(1, missing.exit_code, missing.output.c_str());
  // A recording whose node names are not the home's.
  const std::string other = dir() + "/other.rec";
  LONGS_EQUAL(0, run_sim("record --builtin home --camera features --out " + other).exit_code);
  std::string text = read_all(other);
  for (std::size_t at = text.find("kitchen"); at != std::string::npos; at = text.find("kitchen", at + 1))
    text.replace(at, 7, "galley7");
  std::ofstream(other, std::ios::trunc) << text;
  const Run refused =
      run_sim("label-truth --builtin home --recording " + other + " --out " + dir() + "/x.json");
  LONGS_EQUAL_TEXT(1, refused.exit_code, refused.output.c_str());
  CHECK_TEXT(refused.output.find("node 'galley7' is not in world 'home'") != std::string::npos,
             refused.output.c_str());
}
