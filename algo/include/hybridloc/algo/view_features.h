// Scene features of one camera view: PCA-SIFT keypoints of the rectified left image (sift.h), their
// disparities in the right image and 3D points in the robot frame {R} (stereo_depth.h). Of a view's
// keypoints only those inside its direction's sector are kept (within sector_half_width_px of the
// principal point's column), so neighbouring pan directions never report one surface point twice;
// of those with a stereo match, the strongest (SIFT response, ties by detection order) up to
// max_features. The firmware's camera path and host_sim's rendered camera both use it. No heap: the
// scratch arrays are inside the object (about 100 kB: keep it in static storage or a big object).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/algo/sift_config.h"
#include "hybridloc/algo/stereo_depth.h"
#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct ViewFeatureConfig {
  SiftParams sift;                    // descriptor must be kPcaSift36 (what the map holds)
  double sector_half_width_px = 0.0;  // 0: the whole image
  std::size_t max_features = 256;     // kept per view, strongest first
};

// What the last extract() saw.
struct ViewFeatureCounts {
  std::uint32_t keypoints = 0;  // SIFT keypoints of the left image
  std::uint32_t in_sector = 0;  // of those, inside the sector
  std::uint32_t matched = 0;    // of those, with a stereo 3D point
  std::uint32_t kept = 0;       // appended to the output
  std::uint32_t dropped = 0;    // kept but the output was full
};

class ViewFeatureExtractor {
 public:
  ViewFeatureExtractor(SiftExtractor& sift, StereoDepth& stereo) : sift_(sift), stereo_(stereo) {}
  ViewFeatureExtractor(const ViewFeatureExtractor&) = delete;
  ViewFeatureExtractor& operator=(const ViewFeatureExtractor&) = delete;

  // Appends the view's features to `out`. `keypoint_of` (optional) gets, per appended feature, the
  // index of its keypoint in sift().keypoints() (for labelling a feature with what it shows).
  // Errors: SIFT's and stereo's refusals (see their headers), kInvalidArgument for a descriptor
  // other than kPcaSift36 or a negative sector; kCapacityExceeded when `out` (or `keypoint_of`)
  // filled up: what fitted is kept and the rest counted in counts().dropped.
  Status extract(const GrayImageRef& left, const GrayImageRef& right, const StereoCalibration& calib,
                 const CameraMount& mount, const CaptureAngles& angles, const ViewFeatureConfig& config,
                 VectorRef<Feature>& out, VectorRef<std::uint16_t>* keypoint_of = nullptr);

  const ViewFeatureCounts& counts() const { return counts_; }
  const SiftExtractor& sift() const { return sift_; }

 private:
  SiftExtractor& sift_;
  StereoDepth& stereo_;
  ViewFeatureCounts counts_;
  ImagePoint points_[kCameraMaxKeypoints];
  std::uint16_t which_[kCameraMaxKeypoints];  // keypoint index of points_[j]
  StereoMatch matches_[kCameraMaxKeypoints];
  std::uint16_t order_[kCameraMaxKeypoints];  // matched j, strongest first
};

static_assert(kCameraMaxKeypoints <= 65535, "keypoint indices are 16 bits");
static_assert(kCameraMaxKeypoints <= kStereoMaxKeypoints, "one view's keypoints fit one stereo call");

}  // namespace hybridloc::algo
