// hybridloc-ptu: see ptu.h and docs/pan-tilt.md.
#include <cstdio>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "ptu.h"

int main(int argc, char** argv) {
  if (hybridloc::find_program_option(argc, argv) == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-ptu", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  return hybridloc::tools::run_ptu(argc, argv, stdout, stderr);  // --help, -h there
}
