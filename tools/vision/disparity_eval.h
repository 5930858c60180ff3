// Scores sparse disparities against a ground-truth disparity picture (Middlebury style: 8-bit,
// pixels, 0 = unknown), for `hybridloc-vision stereo --gt` and its tests.
#pragma once

#include <string>
#include <vector>

#include "hybridloc/sim/picture_file.h"

namespace hybridloc::vision {

struct DisparitySample {
  double x_px = 0.0;
  double y_px = 0.0;
  double disparity_px = 0.0;
};

struct DisparityScore {
  int samples = 0;                 // samples given
  int known = 0;                   // with a known (non-zero) GT disparity at the rounded position
  int within = 0;                  // of those, |d - gt| <= tolerance
  double within_rate = 0.0;        // within / known (0 when none is known)
  double mean_abs_error_px = 0.0;  // over the known ones
};

// False with *error when the GT picture's size differs from width x height of the left image.
bool score_disparities(const std::vector<DisparitySample>& samples, const sim::Picture& gt, int width_px,
                       int height_px, double tolerance_px, DisparityScore* out, std::string* error);

}  // namespace hybridloc::vision
