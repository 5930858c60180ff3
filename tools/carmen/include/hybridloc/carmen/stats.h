// Order statistics of a sample, for the evaluation summaries. Host code.
#pragma once

#include <vector>

namespace hybridloc::carmen {

struct Stats {
  double median = 0.0;
  double mean = 0.0;
  double p95 = 0.0;  // 95th percentile
};

// Percentile q in [0, 1] by linear interpolation between order statistics
// (q = 0.5 is the median). 0 for an empty sample.
double percentile(std::vector<double> values, double q);
// Median, mean and 95th percentile; all NaN for an empty sample (nothing measured).
Stats describe(const std::vector<double>& values);

}  // namespace hybridloc::carmen
