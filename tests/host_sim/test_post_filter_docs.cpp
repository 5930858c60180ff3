// The post-filter table as docs/fine_pose.md shows it is what `hybridloc-sim steps` prints from the
// table the localizer runs (algo/post_filter.h): the docs cannot drift from the code.
#include <fstream>
#include <iterator>
#include <string>

#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace {

std::string between_markers(const std::string& text, const std::string& name) {
  const std::string begin = "<!-- " + name + ":begin -->\n", end = "<!-- " + name + ":end -->";
  const std::size_t a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return "(markers missing)";
  return text.substr(a + begin.size(), b - a - begin.size());
}

}  // namespace

TEST_GROUP(PostFilterDocs){};

TEST(PostFilterDocs, TheFinePosePageShowsThePostFilterTableTheLocalizerRuns) {
#ifdef HYBRIDLOC_SIM_BINARY
  const hybridloc::test::ToolRun run = hybridloc::test::run_tool(HYBRIDLOC_SIM_BINARY, "steps");
  LONGS_EQUAL(0, run.exit_code);
  CHECK(run.output.find("| `look_alike` | veto | on |") != std::string::npos);
  std::ifstream in(std::string(HYBRIDLOC_SOURCE_DIR) + "/docs/fine_pose.md");
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  STRCMP_EQUAL(run.output.c_str(), between_markers(page, "post-filter-steps").c_str());
#else
  FAIL("HYBRIDLOC_SIM_BINARY is not defined");
#endif
}
