// Order statistics of a sample, for the evaluation summaries. Host code.
#pragma once

#include <vector>

#include "hybridloc/sim/stats.h"

namespace hybridloc::carmen {

struct Stats {
  double median = 0.0;
  double mean = 0.0;
  double p95 = 0.0;  // 95th percentile
};

using sim::percentile;  // the host reports' one (hybridloc/sim/stats.h)
// Median, mean and 95th percentile; all NaN for an empty sample (nothing measured).
Stats describe(const std::vector<double>& values);

}  // namespace hybridloc::carmen
