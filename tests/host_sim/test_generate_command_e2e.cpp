// `hybridloc-sim generate` end to end: the built binary writes the world generate_world() makes, the
// experiments run on it, and bad options are usage errors.
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hybridloc/sim/world.h"
#include "hybridloc/sim/world_generator.h"
#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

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
    char tmpl[] = "/tmp/hybridloc_generate_e2e_XXXXXX";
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

TEST_GROUP(GenerateCommand){};

TEST(GenerateCommand, WritesTheGeneratedOfficeAndTheExperimentsRunOnIt) {
  const std::string path = dir() + "/office3.world";
  const Run r = run_sim("generate --kind office --seed 3 --out " + path);
  LONGS_EQUAL_TEXT(0, r.exit_code, r.output.c_str());
  CHECK_TEXT(r.output.find("wrote " + path + ": office 'office_3'") != std::string::npos, r.output.c_str());
  GeneratorOptions o;
  o.kind = WorldKind::kOffice;
  o.seed = 3;
  World w;
  std::string error;
  CHECK_TRUE(generate_world(o, &w, &error));
  STRCMP_EQUAL(format_world(w).c_str(), read_all(path).c_str());
  World loaded;
  CHECK_TRUE_TEXT(load_world(path, &loaded, &error), error.c_str());

  const Run e =
      run_sim("experiments --world " + path + " --camera features --positions 3 --out " + dir() + "/exp");
  LONGS_EQUAL_TEXT(0, e.exit_code, e.output.c_str());
  CHECK_TEXT(e.output.find("world 'office_3'") != std::string::npos, e.output.c_str());
}

TEST(GenerateCommand, BadOptionsAreUsageErrors) {
  const std::string out = " --out " + dir() + "/bad.world";
  const Run castle = run_sim("generate --kind castle --seed 1" + out);
  LONGS_EQUAL(2, castle.exit_code);
  CHECK_TEXT(castle.output.find("--kind needs apartment or office") != std::string::npos,
             castle.output.c_str());
  LONGS_EQUAL(2, run_sim("generate --kind office --seed -4" + out).exit_code);
  LONGS_EQUAL(2, run_sim("generate --kind office" + out).exit_code);
  LONGS_EQUAL(2, run_sim("generate --kind office --seed 1 --people 11" + out).exit_code);
  LONGS_EQUAL(1,
              run_sim("generate --kind office --seed 1 --out " + dir() + "/no/such/dir/w.world").exit_code);
}
