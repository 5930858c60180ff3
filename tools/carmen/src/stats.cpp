// Order statistics of a sample (median, mean, 95th percentile); NaN for an empty one.
#include "hybridloc/carmen/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridloc::carmen {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  q = std::clamp(q, 0.0, 1.0);
  const double pos = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + frac * (values[hi] - values[lo]);
}

Stats describe(const std::vector<double>& values) {
  Stats s;
  if (values.empty()) {  // nothing measured: NaN, written as null and "no pose", never as 0
    s.median = s.mean = s.p95 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  s.median = percentile(values, 0.5);
  s.p95 = percentile(values, 0.95);
  return s;
}

}  // namespace hybridloc::carmen
