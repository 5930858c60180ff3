// ViewFeatureExtractor (view_features.h): SIFT, sector, stereo, strongest first.
#include "hybridloc/algo/view_features.h"

#include <algorithm>
#include <cmath>

namespace hybridloc::algo {

Status ViewFeatureExtractor::extract(const GrayImageRef& left, const GrayImageRef& right,
                                     const StereoCalibration& calib, const CameraMount& mount,
                                     const CaptureAngles& angles, const ViewFeatureConfig& config,
                                     VectorRef<Feature>& out, VectorRef<std::uint16_t>* keypoint_of) {
  counts_ = ViewFeatureCounts();
  if (config.sift.descriptor != DescriptorKind::kPcaSift36 || !(config.sector_half_width_px >= 0.0))
    return Status::kInvalidArgument;
  HL_TRY(sift_.extract(left, config.sift));
  const Span<const Keypoint> keypoints = sift_.keypoints();
  const Span<const Descriptor> descriptors = sift_.pca36();
  counts_.keypoints = static_cast<std::uint32_t>(keypoints.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < keypoints.size() && n < kCameraMaxKeypoints; ++i) {
    if (config.sector_half_width_px > 0.0 &&
        std::fabs(static_cast<double>(keypoints[i].x_px) - calib.cx_px) > config.sector_half_width_px) {
      continue;
    }
    points_[n] = ImagePoint{keypoints[i].x_px, keypoints[i].y_px};
    which_[n] = static_cast<std::uint16_t>(i);
    ++n;
  }
  counts_.in_sector = static_cast<std::uint32_t>(n);
  HL_TRY(stereo_.compute(left, right, Span<const ImagePoint>(points_, n), calib, mount, angles,
                         Span<StereoMatch>(matches_, n)));
  std::size_t m = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (matches_[j].valid) order_[m++] = static_cast<std::uint16_t>(j);
  }
  counts_.matched = static_cast<std::uint32_t>(m);
  // Strongest first; equal responses keep detection order (std::sort is in place: no heap).
  std::sort(order_, order_ + m, [&](std::uint16_t a, std::uint16_t b) {
    const float ra = keypoints[which_[a]].response, rb = keypoints[which_[b]].response;
    return ra > rb || (ra == rb && a < b);
  });
  if (m > config.max_features) m = config.max_features;
  Status status = Status::kOk;
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint16_t j = order_[k];
    Feature f;
    f.descriptor = descriptors[which_[j]];
    f.position_mm = matches_[j].robot_mm;
    if (out.full() || (keypoint_of != nullptr && keypoint_of->full())) {
      counts_.dropped = static_cast<std::uint32_t>(m - k);
      status = Status::kCapacityExceeded;
      break;
    }
    (void)out.push_back(f);
    if (keypoint_of != nullptr) (void)keypoint_of->push_back(which_[j]);
    ++counts_.kept;
  }
  return status;
}

}  // namespace hybridloc::algo
