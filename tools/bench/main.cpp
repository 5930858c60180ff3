// hybridloc-bench SUBCOMMAND [options]: speed and memory, beside a peer.
#include <cstring>
#include <iostream>

#include "bench.h"

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "localize") == 0)
    return hybridloc::bench::run_localize(argc - 1, argv + 1);
  if (argc >= 2 && std::strcmp(argv[1], "features") == 0)
    return hybridloc::bench::run_features(argc - 1, argv + 1);
  std::cerr << "usage: hybridloc-bench localize [--repetitions N] [--seed N]\n"
               "       hybridloc-bench features [--peer opencv] [--json OUT] [--image NAME=PATH]...\n";
  return 2;
}
