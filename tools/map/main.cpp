// hybridloc-map: see map_tool.h and docs/map-image.md.
#include <cstdio>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "map_tool.h"

int main(int argc, char** argv) {
  if (hybridloc::find_program_option(argc, argv) == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-map", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  return hybridloc::tools::run_map_tool(argc, argv, stdout, stderr);  // --help, -h there
}
