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

// ZNCC of the fixed window `a` (sums sa, n * variance va_n) against window b of the other image at
// (xb, y0). -1 when b has no variance.
float zncc(const GrayImageRef& a_img, std::int32_t xa, const GrayImageRef& b_img, std::int32_t xb,
           std::int32_t y0, std::int32_t r, std::int32_t n, std::int32_t sum_a, double var_a_n) {
  std::int32_t sum_b = 0, sum_bb = 0, sum_ab = 0;
  for (std::int32_t y = y0 - r; y <= y0 + r; ++y) {
    const std::uint8_t* pa = a_img.row(static_cast<std::uint32_t>(y)) + (xa - r);
    const std::uint8_t* pb = b_img.row(static_cast<std::uint32_t>(y)) + (xb - r);
    for (std::int32_t i = 0; i <= 2 * r; ++i) {
      const std::int32_t va = pa[i], vb = pb[i];
      sum_b += vb;
      sum_bb += vb * vb;
      sum_ab += va * vb;
    }
  }
  const double var_b_n =
      static_cast<double>(n) * sum_bb - static_cast<double>(sum_b) * static_cast<double>(sum_b);
  if (!(var_b_n > 0.0)) return -1.0f;
  const double cov_n =
      static_cast<double>(n) * sum_ab - static_cast<double>(sum_a) * static_cast<double>(sum_b);
  return static_cast<float>(cov_n / std::sqrt(var_a_n * var_b_n));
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

StereoMatch StereoDepth::match_one(const GrayImageRef& left, const GrayImageRef& right, const ImagePoint& p) {
  StereoMatch m;
  m.reject = StereoReject::kOutOfImage;
  const std::int32_t w = static_cast<std::int32_t>(left.width_px());
  const std::int32_t h = static_cast<std::int32_t>(left.height_px());
  const std::int32_t r = config_.window_radius_px;
  if (!std::isfinite(p.x_px) || !std::isfinite(p.y_px)) return m;
  // Round to the pixel whose window is correlated; outside [-0.5, size - 0.5) is off the image.
  const float xf = std::floor(p.x_px + 0.5f), yf = std::floor(p.y_px + 0.5f);
  if (xf < static_cast<float>(r) || yf < static_cast<float>(r) || xf > static_cast<float>(w - 1 - r) ||
      yf > static_cast<float>(h - 1 - r)) {
    return m;
  }
  const std::int32_t xi = static_cast<std::int32_t>(xf), yi = static_cast<std::int32_t>(yf);
  // Candidates: the right window at xi - d must be inside the right image.
  const std::int32_t d_lo = config_.min_disparity_px;
  const std::int32_t d_hi = xi - r < config_.max_disparity_px ? xi - r : config_.max_disparity_px;
  if (d_hi - d_lo < 2) return m;  // fewer than three candidates: no peak can be found

  const std::int32_t n = (2 * r + 1) * (2 * r + 1);
  const WindowSums ls = window_sums(left, xi, yi, r);
  const double var_l_n = static_cast<double>(n) * ls.sum_sq - static_cast<double>(ls.sum) * ls.sum;
  const double stddev = var_l_n > 0.0 ? std::sqrt(var_l_n) / n : 0.0;
  if (!(stddev >= static_cast<double>(config_.min_texture_stddev)) || !(var_l_n > 0.0)) {
    m.reject = StereoReject::kLowTexture;
    return m;
  }

  // Cost curve (ZNCC, higher is better) over the disparity range.
  std::int32_t best_d = d_lo;
  float best = -2.0f;
  for (std::int32_t d = d_lo; d <= d_hi; ++d) {
    const float s = zncc(left, xi, right, xi - d, yi, r, n, ls.sum, var_l_n);
    score_[d - d_lo] = s;
    if (s > best) {
      best = s;
      best_d = d;
    }
  }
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
  if (second > -2.0f && cost_best > config_.uniqueness_ratio * cost_second) {
    m.reject = StereoReject::kAmbiguous;
    return m;
  }

  // Left-right consistency: the right window at xr searched back along the left row.
  const std::int32_t xr = xi - best_d;
  const WindowSums rs = window_sums(right, xr, yi, r);
  const double var_r_n = static_cast<double>(n) * rs.sum_sq - static_cast<double>(rs.sum) * rs.sum;
  std::int32_t back_d = best_d;
  float back_best = -2.0f;
  const std::int32_t back_hi =
      (w - 1 - r) - xr < config_.max_disparity_px ? (w - 1 - r) - xr : config_.max_disparity_px;
  for (std::int32_t d = d_lo; d <= back_hi; ++d) {
    const float s = zncc(right, xr, left, xr + d, yi, r, n, rs.sum, var_r_n);
    if (s > back_best) {
      back_best = s;
      back_d = d;
    }
  }
  const std::int32_t diff = back_d > best_d ? back_d - best_d : best_d - back_d;
  if (!(var_r_n > 0.0) || diff > config_.left_right_tolerance_px) {
    m.reject = StereoReject::kLeftRightInconsistent;
    return m;
  }

  // Sub-pixel: the vertex of the parabola through the peak and its two neighbours.
  const float sm = score_[best_d - 1 - d_lo], s0 = score_[best_d - d_lo], sp = score_[best_d + 1 - d_lo];
  const float denom = sm - 2.0f * s0 + sp;
  float offset = 0.0f;
  if (denom < 0.0f) {
    offset = 0.5f * (sm - sp) / denom;
    if (offset > 0.5f) offset = 0.5f;
    if (offset < -0.5f) offset = -0.5f;
  }
  m.disparity_px = static_cast<float>(best_d) + offset;
  m.valid = true;
  m.reject = StereoReject::kNone;
  return m;
}

Status StereoDepth::match(const GrayImageRef& left, const GrayImageRef& right,
                          Span<const ImagePoint> keypoints, Span<StereoMatch> out) {
  Status s = Status::kOk;
  if (!image_ok(left) || !image_ok(right) || left.width_px() != right.width_px() ||
      left.height_px() != right.height_px()) {
    s = Status::kInvalidArgument;
  } else if (left.width_px() > kStereoMaxImageSidePx || left.height_px() > kStereoMaxImageSidePx ||
             keypoints.size() > kStereoMaxKeypoints) {
    s = Status::kCapacityExceeded;
  } else if (out.size() < keypoints.size() || (keypoints.size() > 0 && keypoints.data() == nullptr)) {
    s = Status::kBufferTooSmall;
  }
  if (s != Status::kOk) {
    ++counters_.refused_calls;
    return s;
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
  Status s = calib.check();
  if (s == Status::kOk) s = mount.check();
  if (s == Status::kOk && (!std::isfinite(angles.pan_rad) || !std::isfinite(angles.tilt_rad))) {
    s = Status::kNonFiniteInput;
  }
  if (s == Status::kOk && matches.size() < keypoints.size()) s = Status::kBufferTooSmall;
  if (s != Status::kOk) {
    ++counters_.refused_calls;
    return s;
  }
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
  Status s = calib.check();
  if (s == Status::kOk) s = mount.check();
  if (s != Status::kOk) {
    ++counters_.refused_calls;
    return s;
  }
  HL_TRY(match(left, right, keypoints, out));
  return locate(calib, mount, angles, keypoints, out);
}

}  // namespace hybridloc::algo
