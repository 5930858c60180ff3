// hybridloc-carmen: the fine-pose stage on CARMEN logs with ground-truth relations (eval_cli.h).
#include <iostream>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "hybridloc/carmen/eval_cli.h"

int main(int argc, char** argv) {
  if (hybridloc::find_program_option(argc, argv) == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-carmen", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  return hybridloc::carmen::carmen_main(argc, argv, std::cout, std::cerr);  // --help, -h there
}
