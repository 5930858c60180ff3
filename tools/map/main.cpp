// hybridloc-map: see map_tool.h and docs/map-image.md.
#include <cstdio>
#include <exception>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "map_tool.h"

int main(int argc, char** argv) {
  if (hybridloc::find_program_option(argc, argv) == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-map", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  // No exception leaves main (an uncaught one aborts with 134): what escapes the tool is a file error.
  try {
    return hybridloc::tools::run_map_tool(argc, argv, stdout, stderr);  // --help, -h there
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hybridloc-map: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "hybridloc-map: an unexpected error\n");
  }
  return hybridloc::tools::kMapFileError;
}
