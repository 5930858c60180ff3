// Benchmark entry points of hybridloc-bench.
#pragma once

namespace hybridloc::bench {

int run_localize(int argc, char** argv);
int run_features(int argc, char** argv);

}  // namespace hybridloc::bench
