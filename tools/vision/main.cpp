// hybridloc-vision entry point: forwards the command line to run_vision() (vision.h).
#include <iostream>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "vision.h"

int main(int argc, char** argv) {
  if (hybridloc::find_program_option(argc, argv) == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-vision", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  std::vector<std::string> args(argv + 1, argv + argc);  // --help, -h: run_vision
  return hybridloc::vision::run_vision(args, std::cout, std::cerr);
}
