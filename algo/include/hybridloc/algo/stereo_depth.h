// Stereo depth for features: each left keypoint's disparity in the rectified right image (ZNCC
// over a square window along the same row, texture and uniqueness checks, sub-pixel parabola,
// left-right consistency), then its 3D point in the robot frame. Allocation-free: the only
// scratch is the cost curve inside the object. Called by whoever turns a stereo capture into
// scene features (the vision tool, tools/vision; the localization service). Decisions and
// measured figures: docs/stereo.md.
#pragma once

#include <cstdint>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/stereo_config.h"
#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// A keypoint position in the left image (x right, y down, origin top-left pixel centre).
struct ImagePoint {
  float x_px = 0.0f;
  float y_px = 0.0f;
};

// Why a keypoint has no disparity (kNone when it has one).
enum class StereoReject : std::uint8_t {
  kNone = 0,
  kOutOfImage,             // the window around the keypoint, or every candidate, is outside an image
  kLowTexture,             // the left window's gray-level deviation is under min_texture_stddev
  kLowCorrelation,         // the best ZNCC is under min_zncc
  kAmbiguous,              // another peak of the cost curve is nearly as good (uniqueness_ratio)
  kLeftRightInconsistent,  // matching the right window back into the left row lands elsewhere
  kOutOfRange,  // the best match is at a limit of the disparity range, or the depth beyond max_range_mm
};
const char* stereo_reject_name(StereoReject r);

struct StereoConfig {
  std::int32_t min_disparity_px = 0;    // search range along the row, inclusive
  std::int32_t max_disparity_px = 256;  // <= kStereoMaxDisparityPx
  std::int32_t window_radius_px = 5;    // window side 2 r + 1, 1 <= r <= kStereoMaxWindowRadiusPx
  float min_texture_stddev = 3.0f;      // gray levels, of the left window
  float min_zncc = 0.8f;                // best score needed
  // Ambiguous when max(1 - best, 0.005) > uniqueness_ratio * max(1 - second, 0.005), the second
  // being the best other local maximum more than one pixel from the best. 1 disables the check.
  float uniqueness_ratio = 0.8f;
  // The right-to-left match must land within this many pixels of the left keypoint's column.
  std::int32_t left_right_tolerance_px = 1;
  // Points farther than this from the left eye (camera z) are out of range; 0 = no limit.
  float max_range_mm = 0.0f;

  // kInvalidArgument when a value is outside its documented range.
  Status check() const;
};

// One keypoint's result.
struct StereoMatch {
  float disparity_px = 0.0f;  // sub-pixel; valid only when valid
  float zncc = 0.0f;          // best score (also set for most rejections, for diagnosis)
  bool valid = false;
  StereoReject reject = StereoReject::kOutOfImage;
  Point3 robot_mm;  // set by locate()/compute() when valid
};

// Counts since the last reset_counters(), per keypoint and per refused call.
struct StereoCounters {
  std::uint32_t keypoints = 0;  // keypoints examined
  std::uint32_t matched = 0;
  std::uint32_t out_of_image = 0;
  std::uint32_t low_texture = 0;
  std::uint32_t low_correlation = 0;
  std::uint32_t ambiguous = 0;
  std::uint32_t left_right_inconsistent = 0;
  std::uint32_t out_of_range = 0;
  std::uint32_t refused_calls = 0;  // calls that returned an error (sizes, capacity, arguments)
};

class StereoDepth {
 public:
  StereoDepth() = default;
  explicit StereoDepth(const StereoConfig& config) : config_(config) {}

  // kInvalidArgument (and nothing changes) when config.check() fails.
  Status set_config(const StereoConfig& config);
  const StereoConfig& config() const { return config_; }

  // Disparity of every keypoint: out[i] for keypoints[i]. Errors (counted in refused_calls, out
  // untouched): kInvalidArgument when the two images differ in size or one is empty,
  // kCapacityExceeded when an image side is over kStereoMaxImageSidePx or there are more than
  // kStereoMaxKeypoints keypoints, kBufferTooSmall when out is shorter than keypoints.
  Status match(const GrayImageRef& left, const GrayImageRef& right, Span<const ImagePoint> keypoints,
               Span<StereoMatch> out);

  // 3D points of the valid entries of `matches` (from match() on the same keypoints) in {R}; a
  // point beyond config.max_range_mm becomes invalid (kOutOfRange, counted). Errors: the checks
  // of calib and mount, kBufferTooSmall when matches is shorter than keypoints.
  Status locate(const StereoCalibration& calib, const CameraMount& mount, const CaptureAngles& angles,
                Span<const ImagePoint> keypoints, Span<StereoMatch> matches);

  // match() then locate().
  Status compute(const GrayImageRef& left, const GrayImageRef& right, Span<const ImagePoint> keypoints,
                 const StereoCalibration& calib, const CameraMount& mount, const CaptureAngles& angles,
                 Span<StereoMatch> out);

  const StereoCounters& counters() const { return counters_; }
  void reset_counters() { counters_ = StereoCounters(); }
  // Why the last refused call was refused ("" when none was): a sentence for logs.
  const char* last_refusal() const { return last_refusal_; }

 private:
  StereoMatch match_one(const GrayImageRef& left, const GrayImageRef& right, const ImagePoint& p);
  // Steps of match_one(). forward_peak: fills score_ (ZNCC per disparity d_lo..d_hi of the left
  // window at (xi, yi)), returns the best disparity and its score in *best (start value -2).
  std::int32_t forward_peak(const GrayImageRef& left, const GrayImageRef& right, std::int32_t xi,
                            std::int32_t yi, std::int32_t d_lo, std::int32_t d_hi, std::int32_t sum_l,
                            double var_l_n, float* best);
  // Another local maximum of score_ more than one pixel from best_d nearly as good (uniqueness_ratio).
  bool ambiguous(std::int32_t d_lo, std::int32_t d_hi, std::int32_t best_d, float best) const;
  // Matching the right window at xi - best_d back along the left row lands farther than
  // left_right_tolerance_px from xi (or that window is flat). Overwrites back_score_.
  bool left_right_inconsistent(const GrayImageRef& left, const GrayImageRef& right, std::int32_t xi,
                               std::int32_t yi, std::int32_t best_d);
  // out[t] = ZNCC of the window of `a` centred at (xa, y0) against the window of `b` centred at
  // (xb0 + t, y0), t < count (count <= kStereoMaxDisparityPx + 1; every window inside its image).
  void correlate(const GrayImageRef& a, std::int32_t xa, const GrayImageRef& b, std::int32_t xb0,
                 std::int32_t count, std::int32_t y0, std::int32_t sum_a, double var_a_n, float* out);
  void count(StereoReject r);
  Status refuse(Status s, const char* why);  // counts and records a refused call

  StereoConfig config_;
  StereoCounters counters_;
  const char* last_refusal_ = "";
  // Scratch of one keypoint: ZNCC per disparity (forward), ZNCC of the right-to-left search, the
  // sums of products per candidate, and column sums of the candidates' rows.
  float score_[kStereoMaxDisparityPx + 1] = {};
  float back_score_[kStereoMaxDisparityPx + 1] = {};
  std::int32_t products_[kStereoMaxDisparityPx + 1] = {};
  std::int32_t column_sum_[kStereoMaxDisparityPx + 2 * kStereoMaxWindowRadiusPx + 1] = {};
  std::int32_t column_sum_sq_[kStereoMaxDisparityPx + 2 * kStereoMaxWindowRadiusPx + 1] = {};
};

}  // namespace hybridloc::algo
