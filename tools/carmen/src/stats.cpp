// Order statistics of a sample (median, mean, 95th percentile); NaN for an empty one. The percentile
// is the host reports' one (hybridloc/sim/stats.h).
#include "hybridloc/carmen/stats.h"

#include <limits>

namespace hybridloc::carmen {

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
