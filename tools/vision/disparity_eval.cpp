// Ground-truth disparity scoring (disparity_eval.h).
#include "disparity_eval.h"

#include <cmath>

namespace hybridloc::vision {

bool score_disparities(const std::vector<DisparitySample>& samples, const sim::Picture& gt, int width_px,
                       int height_px, double tolerance_px, DisparityScore* out, std::string* error) {
  if (gt.width_px != width_px || gt.height_px != height_px) {
    if (error != nullptr) {
      *error = "ground truth is " + std::to_string(gt.width_px) + " x " + std::to_string(gt.height_px) +
               " px but the left image is " + std::to_string(width_px) + " x " + std::to_string(height_px) +
               " px";
    }
    return false;
  }
  DisparityScore s;
  double sum_err = 0.0;
  for (const DisparitySample& p : samples) {
    ++s.samples;
    const long x = std::lround(p.x_px), y = std::lround(p.y_px);
    if (x < 0 || y < 0 || x >= width_px || y >= height_px) continue;
    const int g = gt.at(static_cast<int>(x), static_cast<int>(y));
    if (g == 0) continue;
    ++s.known;
    const double err = std::fabs(p.disparity_px - g);
    sum_err += err;
    if (err <= tolerance_px) ++s.within;
  }
  if (s.known > 0) {
    s.within_rate = static_cast<double>(s.within) / s.known;
    s.mean_abs_error_px = sum_err / s.known;
  }
  *out = s;
  return true;
}

}  // namespace hybridloc::vision
