// Brute-force ratio-test matching (matching.h).
#include "matching.h"

#include <cmath>
#include <limits>

namespace hybridloc::vision {

std::vector<Match> ratio_matches(const std::vector<float>& a, const std::vector<float>& b, std::size_t dim,
                                 double ratio) {
  std::vector<Match> out;
  if (dim == 0) return out;
  const std::size_t na = a.size() / dim, nb = b.size() / dim;
  if (nb < 2) return out;
  const double r2 = ratio * ratio;
  for (std::size_t i = 0; i < na; ++i) {
    const float* p = a.data() + i * dim;
    float best = std::numeric_limits<float>::infinity(), second = best;
    std::size_t best_j = 0;
    for (std::size_t j = 0; j < nb; ++j) {
      const float* q = b.data() + j * dim;
      float d = 0.0f;
      for (std::size_t k = 0; k < dim; ++k) {
        const float t = p[k] - q[k];
        d += t * t;
      }
      if (d < best) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (static_cast<double>(best) < r2 * static_cast<double>(second)) {
      out.push_back(Match{static_cast<int>(i), static_cast<int>(best_j), std::sqrt(best)});
    }
  }
  return out;
}

}  // namespace hybridloc::vision
