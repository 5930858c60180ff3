// Order statistics of the host reports: host_sim's experiments and hybridloc-carmen's evaluation.
// Host code.
#pragma once

#include <vector>

namespace hybridloc::sim {

// Percentile q in [0, 1] (clamped) by linear interpolation between order statistics (q = 0.5 is the
// median). 0 for an empty sample.
double percentile(std::vector<double> values, double q);

}  // namespace hybridloc::sim
