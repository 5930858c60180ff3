// Descriptor matching for the vision tool (vision.cpp): brute-force nearest neighbour with Lowe's
// ratio test over flat float descriptors of any length (PCA-SIFT-36 or SIFT-128).
#pragma once

#include <cstddef>
#include <vector>

namespace hybridloc::vision {

struct Match {
  int a = 0;  // index in the first set
  int b = 0;  // index of its nearest neighbour in the second set
  float distance = 0.0f;
};

// a and b hold na x dim and nb x dim floats. A match is kept when the nearest distance is below
// ratio x the second nearest (nb >= 2).
std::vector<Match> ratio_matches(const std::vector<float>& a, const std::vector<float>& b, std::size_t dim,
                                 double ratio);

}  // namespace hybridloc::vision
