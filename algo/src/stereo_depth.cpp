// StereoDepth: sparse disparity of left keypoints by ZNCC along the rectified row, with texture,
// uniqueness and left-right checks and a sub-pixel parabola; then 3D points through
// stereo_geometry. Declared in stereo_depth.h; decisions and measured figures in docs/stereo.md.
#include "hybridloc/algo/stereo_depth.h"

#include <cmath>
#include <cstdint>

namespace hybridloc::algo {
namespace {

// Smallest cost (1 - ZNCC) the uniqueness test distinguishes: below it scores are equal.
constexpr float kMinCost = 0.005f;

// Sums of one window, integers (exact; the bounds are asserted in stereo_config.h).
struct WindowSums {
  std::int32_t sum = 0;
  std::int32_t sum_sq = 0;
};

WindowSums window_sums(const GrayImageRef& img, std::int32_t x0, std::int32_t y0, std::int32_t r) {
  WindowSums s;
  for (std::int32_t y = y0 - r; y <= y0 + r; ++y) {
    const std::uint8_t* p = img.row(static_cast<std::uint32_t>(y)) + (x0 - r);
    for (std::int32_t i = 0; i <= 2 * r; ++i) {
      const std::int32_t v = p[i];
      s.sum += v;
      s.sum_sq += v * v;
    }
  }
  return s;
}

// n^2 times the variance of a window of n pixels: n sum(v^2) - sum(v)^2 (0 for a flat window).
double variance_n(const WindowSums& s, std::int32_t n) {
  return static_cast<double>(n) * s.sum_sq - static_cast<double>(s.sum) * s.sum;
}

// The pixel (xi, yi) whose window is correlated for keypoint p; false when p is not finite or the
// window of radius r around it is not inside the w x h image.
bool window_pixel(const ImagePoint& p, std::int32_t w, std::int32_t h, std::int32_t r, std::int32_t* xi,
                  std::int32_t* yi) {
  if (!std::isfinite(p.x_px) || !std::isfinite(p.y_px)) return false;
  // Round to the pixel whose window is correlated; outside [-0.5, size - 0.5) is off the image.
  const float xf = std::floor(p.x_px + 0.5f), yf = std::floor(p.y_px + 0.5f);
  if (xf < static_cast<float>(r) || yf < static_cast<float>(r) || xf > static_cast<float>(w - 1 - r) ||
      yf > static_cast<float>(h - 1 - r)) {
    return false;
  }
  *xi = static_cast<std::int32_t>(xf);
  *yi = static_cast<std::int32_t>(yf);
  return true;
}

// Sub-pixel: the vertex of the parabola through the peak s0 and its neighbours sm (d - 1) and
// sp (d + 1), within half a pixel; 0 when the three do not make a peak.
float subpixel_offset(float sm, float s0, float sp) {
  const float denom = sm - 2.0f * s0 + sp;
  float offset = 0.0f;
  if (denom < 0.0f) {
    offset = 0.5f * (sm - sp) / denom;
    if (offset > 0.5f) offset = 0.5f;
    if (offset < -0.5f) offset = -0.5f;
  }
  return offset;
}

bool image_ok(const GrayImageRef& img) {
  return img.data() != nullptr && img.width_px() > 0 && img.height_px() > 0;
}

}  // namespace

const char* stereo_reject_name(StereoReject r) {
  switch (r) {
    case StereoReject::kNone:
      return "none";
    case StereoReject::kOutOfImage:
      return "out of image";
    case StereoReject::kLowTexture:
      return "low texture";
    case StereoReject::kLowCorrelation:
      return "low correlation";
    case StereoReject::kAmbiguous:
      return "ambiguous";
    case StereoReject::kLeftRightInconsistent:
      return "left-right inconsistent";
    case StereoReject::kOutOfRange:
      return "out of range";
  }
  return "unknown";
}

Status StereoConfig::check() const {
  if (min_disparity_px < 0 || max_disparity_px <= min_disparity_px ||
      max_disparity_px > kStereoMaxDisparityPx) {
    return Status::kInvalidArgument;
  }
  if (window_radius_px < 1 || window_radius_px > kStereoMaxWindowRadiusPx) return Status::kInvalidArgument;
  if (!std::isfinite(min_texture_stddev) || min_texture_stddev < 0.0f) return Status::kInvalidArgument;
  if (!std::isfinite(min_zncc) || min_zncc < -1.0f || min_zncc > 1.0f) return Status::kInvalidArgument;
  if (!std::isfinite(uniqueness_ratio) || uniqueness_ratio <= 0.0f || uniqueness_ratio > 1.0f) {
    return Status::kInvalidArgument;
  }
  if (left_right_tolerance_px < 0) return Status::kInvalidArgument;
  if (!std::isfinite(max_range_mm) || max_range_mm < 0.0f) return Status::kInvalidArgument;
  return Status::kOk;
}

Status StereoDepth::set_config(const StereoConfig& config) {
  HL_TRY(config.check());
  config_ = config;
  return Status::kOk;
}

void StereoDepth::count(StereoReject r) {
  switch (r) {
    case StereoReject::kNone:
      ++counters_.matched;
      break;
    case StereoReject::kOutOfImage:
      ++counters_.out_of_image;
      break;
    case StereoReject::kLowTexture:
      ++counters_.low_texture;
      break;
    case StereoReject::kLowCorrelation:
      ++counters_.low_correlation;
      break;
    case StereoReject::kAmbiguous:
      ++counters_.ambiguous;
      break;
    case StereoReject::kLeftRightInconsistent:
      ++counters_.left_right_inconsistent;
      break;
    case StereoReject::kOutOfRange:
      ++counters_.out_of_range;
      break;
  }
}

void StereoDepth::correlate(const GrayImageRef& a, std::int32_t xa, const GrayImageRef& b, std::int32_t xb0,
                            std::int32_t count, std::int32_t y0, std::int32_t sum_a, double var_a_n,
                            float* out) {
  const std::int32_t r = config_.window_radius_px;
  const std::int32_t side = 2 * r + 1;
  const std::int32_t n = side * side;
  const std::int32_t columns = count + 2 * r;
  for (std::int32_t t = 0; t < count; ++t) products_[t] = 0;
  for (std::int32_t c = 0; c < columns; ++c) {
    column_sum_[c] = 0;
    column_sum_sq_[c] = 0;
  }
  // Sums of products for every candidate at once: each pixel of the fixed window multiplies a
  // contiguous run of the other row (one long loop the compiler vectorizes).
  for (std::int32_t y = y0 - r; y <= y0 + r; ++y) {
    const std::uint8_t* pa = a.row(static_cast<std::uint32_t>(y)) + (xa - r);
    const std::uint8_t* pb = b.row(static_cast<std::uint32_t>(y)) + (xb0 - r);
    for (std::int32_t i = 0; i < side; ++i) {
      const std::int32_t va = pa[i];
      const std::uint8_t* run = pb + i;
      for (std::int32_t t = 0; t < count; ++t) products_[t] += va * static_cast<std::int32_t>(run[t]);
    }
    for (std::int32_t c = 0; c < columns; ++c) {
      const std::int32_t v = pb[c];
      column_sum_[c] += v;
      column_sum_sq_[c] += v * v;
    }
  }
  // Window sums of the candidates slide along the column sums.
  std::int32_t sum_b = 0, sum_bb = 0;
  for (std::int32_t c = 0; c < side; ++c) {
    sum_b += column_sum_[c];
    sum_bb += column_sum_sq_[c];
  }
  for (std::int32_t t = 0; t < count; ++t) {
    if (t > 0) {
      sum_b += column_sum_[t + side - 1] - column_sum_[t - 1];
      sum_bb += column_sum_sq_[t + side - 1] - column_sum_sq_[t - 1];
    }
    const double var_b_n =
        static_cast<double>(n) * sum_bb - static_cast<double>(sum_b) * static_cast<double>(sum_b);
    if (!(var_b_n > 0.0) || !(var_a_n > 0.0)) {
      out[t] = -1.0f;
      continue;
    }
    const double cov_n =
        static_cast<double>(n) * products_[t] - static_cast<double>(sum_a) * static_cast<double>(sum_b);
    out[t] = static_cast<float>(cov_n / std::sqrt(var_a_n * var_b_n));
  }
}

StereoMatch StereoDepth::match_one(const GrayImageRef& left, const GrayImageRef& right, const ImagePoint& p) {
  StereoMatch m;
  m.reject = StereoReject::kOutOfImage;
  const std::int32_t w = static_cast<std::int32_t>(left.width_px());
  const std::int32_t h = static_cast<std::int32_t>(left.height_px());
  const std::int32_t r = config_.window_radius_px;
  std::int32_t xi = 0, yi = 0;
  if (!window_pixel(p, w, h, r, &xi, &yi)) return m;
  // Candidates: the right window at xi - d must be inside the right image.
  const std::int32_t d_lo = config_.min_disparity_px;
  const std::int32_t d_hi = xi - r < config_.max_disparity_px ? xi - r : config_.max_disparity_px;
  if (d_hi - d_lo < 2) return m;  // fewer than three candidates: no peak can be found

  const std::int32_t n = (2 * r + 1) * (2 * r + 1);
  const WindowSums ls = window_sums(left, xi, yi, r);
  const double var_l_n = variance_n(ls, n);
  const double stddev = var_l_n > 0.0 ? std::sqrt(var_l_n) / n : 0.0;
  if (!(stddev >= static_cast<double>(config_.min_texture_stddev)) || !(var_l_n > 0.0)) {
    m.reject = StereoReject::kLowTexture;
    return m;
  }

  float best = -2.0f;
  const std::int32_t best_d = forward_peak(left, right, xi, yi, d_lo, d_hi, ls.sum, var_l_n, &best);
  m.zncc = best;
  if (best < config_.min_zncc) {
    m.reject = StereoReject::kLowCorrelation;
    return m;
  }
  if (best_d == d_lo || best_d == d_hi) {
    // The peak may lie beyond the searched range: at the configured limits it is out of range,
    // at the image border the true match is outside the right image.
    m.reject = (best_d == d_hi && d_hi < config_.max_disparity_px) ? StereoReject::kOutOfImage
                                                                   : StereoReject::kOutOfRange;
    return m;
  }
  if (ambiguous(d_lo, d_hi, best_d, best)) {
    m.reject = StereoReject::kAmbiguous;
    return m;
  }
  if (left_right_inconsistent(left, right, xi, yi, best_d)) {
    m.reject = StereoReject::kLeftRightInconsistent;
    return m;
  }
  m.disparity_px =
      static_cast<float>(best_d) +
      subpixel_offset(score_[best_d - 1 - d_lo], score_[best_d - d_lo], score_[best_d + 1 - d_lo]);
  m.valid = true;
  m.reject = StereoReject::kNone;
  return m;
}

std::int32_t StereoDepth::forward_peak(const GrayImageRef& left, const GrayImageRef& right, std::int32_t xi,
                                       std::int32_t yi, std::int32_t d_lo, std::int32_t d_hi,
                                       std::int32_t sum_l, double var_l_n, float* best) {
  // Cost curve (ZNCC, higher is better) over the disparity range: right centres xi - d_hi ..
  // xi - d_lo, so back_score_[t] is disparity d_hi - t; score_ is indexed by d - d_lo.
  const std::int32_t count = d_hi - d_lo + 1;
  correlate(left, xi, right, xi - d_hi, count, yi, sum_l, var_l_n, back_score_);
  for (std::int32_t t = 0; t < count; ++t) score_[d_hi - t - d_lo] = back_score_[t];
  std::int32_t best_d = d_lo;
  for (std::int32_t d = d_lo; d <= d_hi; ++d) {
    const float s = score_[d - d_lo];
    if (s > *best) {
      *best = s;
      best_d = d;
    }
  }
  return best_d;
}

bool StereoDepth::ambiguous(std::int32_t d_lo, std::int32_t d_hi, std::int32_t best_d, float best) const {
  // Uniqueness: the best other local maximum more than one pixel away.
  float second = -2.0f;
  for (std::int32_t d = d_lo; d <= d_hi; ++d) {
    if (d >= best_d - 1 && d <= best_d + 1) continue;
    const float s = score_[d - d_lo];
    const bool ge_prev = d == d_lo || s >= score_[d - 1 - d_lo];
    const bool ge_next = d == d_hi || s >= score_[d + 1 - d_lo];
    if (ge_prev && ge_next && s > second) second = s;
  }
  // Costs 1 - ZNCC are floored so that two perfect peaks (a repeated pattern) are ambiguous too.
  const float cost_best = 1.0f - best > kMinCost ? 1.0f - best : kMinCost;
  const float cost_second = 1.0f - second > kMinCost ? 1.0f - second : kMinCost;
  return second > -2.0f && cost_best > config_.uniqueness_ratio * cost_second;
}

bool StereoDepth::left_right_inconsistent(const GrayImageRef& left, const GrayImageRef& right,
                                          std::int32_t xi, std::int32_t yi, std::int32_t best_d) {
  // Left-right consistency: the right window at xr searched back along the left row.
  const std::int32_t w = static_cast<std::int32_t>(left.width_px());
  const std::int32_t r = config_.window_radius_px;
  const std::int32_t n = (2 * r + 1) * (2 * r + 1);
  const std::int32_t d_lo = config_.min_disparity_px;
  const std::int32_t xr = xi - best_d;
  const WindowSums rs = window_sums(right, xr, yi, r);
  const double var_r_n = variance_n(rs, n);
  std::int32_t back_d = best_d;
  float back_best = -2.0f;
  const std::int32_t back_hi =
      (w - 1 - r) - xr < config_.max_disparity_px ? (w - 1 - r) - xr : config_.max_disparity_px;
  if (back_hi >= d_lo)
    correlate(right, xr, left, xr + d_lo, back_hi - d_lo + 1, yi, rs.sum, var_r_n, back_score_);
  for (std::int32_t d = d_lo; d <= back_hi; ++d) {
    const float s = back_score_[d - d_lo];
    if (s > back_best) {
      back_best = s;
      back_d = d;
    }
  }
  const std::int32_t diff = back_d > best_d ? back_d - best_d : best_d - back_d;
  return !(var_r_n > 0.0) || diff > config_.left_right_tolerance_px;
}

Status StereoDepth::refuse(Status s, const char* why) {
  ++counters_.refused_calls;
  last_refusal_ = why;
  return s;
}

Status StereoDepth::match(const GrayImageRef& left, const GrayImageRef& right,
                          Span<const ImagePoint> keypoints, Span<StereoMatch> out) {
  if (!image_ok(left) || !image_ok(right)) return refuse(Status::kInvalidArgument, "an image is empty");
  if (left.width_px() != right.width_px() || left.height_px() != right.height_px()) {
    return refuse(Status::kInvalidArgument, "the left and right images differ in size");
  }
  if (left.width_px() > kStereoMaxImageSidePx || left.height_px() > kStereoMaxImageSidePx) {
    return refuse(Status::kCapacityExceeded, "an image side is over kStereoMaxImageSidePx");
  }
  if (keypoints.size() > kStereoMaxKeypoints) {
    return refuse(Status::kCapacityExceeded, "more keypoints than kStereoMaxKeypoints");
  }
  if (out.size() < keypoints.size() || (keypoints.size() > 0 && keypoints.data() == nullptr)) {
    return refuse(Status::kBufferTooSmall, "the output is shorter than the keypoints");
  }
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    out[i] = match_one(left, right, keypoints[i]);
    ++counters_.keypoints;
    count(out[i].reject);
  }
  return Status::kOk;
}

Status StereoDepth::locate(const StereoCalibration& calib, const CameraMount& mount,
                           const CaptureAngles& angles, Span<const ImagePoint> keypoints,
                           Span<StereoMatch> matches) {
  if (calib.check() != Status::kOk) return refuse(calib.check(), "the calibration is not usable");
  if (mount.check() != Status::kOk) return refuse(mount.check(), "the camera mount has NaN or infinity");
  if (!std::isfinite(angles.pan_rad) || !std::isfinite(angles.tilt_rad)) {
    return refuse(Status::kNonFiniteInput, "the pan/tilt angles have NaN or infinity");
  }
  if (matches.size() < keypoints.size())
    return refuse(Status::kBufferTooSmall, "the matches are fewer than the keypoints");
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    StereoMatch& m = matches[i];
    if (!m.valid) continue;
    const Result<Point3> cam = camera_point_mm(calib, keypoints[i].x_px, keypoints[i].y_px, m.disparity_px);
    const bool beyond = cam.ok() && config_.max_range_mm > 0.0f && cam->z_mm > config_.max_range_mm;
    if (!cam.ok() || beyond) {
      m.valid = false;
      m.reject = StereoReject::kOutOfRange;
      if (counters_.matched > 0) --counters_.matched;
      ++counters_.out_of_range;
      continue;
    }
    m.robot_mm = camera_to_robot_mm(cam.value(), mount, angles);
  }
  return Status::kOk;
}

Status StereoDepth::compute(const GrayImageRef& left, const GrayImageRef& right,
                            Span<const ImagePoint> keypoints, const StereoCalibration& calib,
                            const CameraMount& mount, const CaptureAngles& angles, Span<StereoMatch> out) {
  // Check the geometry first so that a bad calibration refuses the call before any work.
  if (calib.check() != Status::kOk) return refuse(calib.check(), "the calibration is not usable");
  if (mount.check() != Status::kOk) return refuse(mount.check(), "the camera mount has NaN or infinity");
  HL_TRY(match(left, right, keypoints, out));
  return locate(calib, mount, angles, keypoints, out);
}

}  // namespace hybridloc::algo
