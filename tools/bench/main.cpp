// hybridloc-bench SUBCOMMAND [options]: speed and memory, beside a peer.
#include <cstdio>
#include <cstring>
#include <iostream>

#include "bench.h"
#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"

namespace {

void print_usage(std::ostream& os) {
  os << "usage: hybridloc-bench localize [--repetitions N] [--seed N]\n"
        "       hybridloc-bench features [--peer opencv] [--json OUT] [--image NAME=PATH]...\n"
        "       hybridloc-bench [COMMAND] --help | -h | --version\n";
}

}  // namespace

int main(int argc, char** argv) {
  // --help, -h, --version anywhere (`hybridloc-bench features --help` too): on stdout, exit 0.
  const hybridloc::ProgramOption asked = hybridloc::find_program_option(argc, argv);
  if (asked == hybridloc::ProgramOption::kHelp) {
    print_usage(std::cout);
    return 0;
  }
  if (asked == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-bench", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "localize") == 0)
    return hybridloc::bench::run_localize(argc - 1, argv + 1);
  if (argc >= 2 && std::strcmp(argv[1], "features") == 0)
    return hybridloc::bench::run_features(argc - 1, argv + 1);
  if (argc >= 2) std::cerr << "hybridloc-bench: unknown command '" << argv[1] << "'\n";
  print_usage(std::cerr);
  return 2;
}
