// Features of a recorded view computed from its rectified stereo pair, for a bag that carries images but
// no /hybridloc/features: PCA-SIFT keypoints of the left image, their stereo matches and 3D points in the
// robot frame (algo's ViewFeatureExtractor, as host_sim's rendered camera and the firmware's camera path
// do), each feature with its pixel and response. Private to the mapping layer.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping::detail {

struct StereoPairView {
  int width = 0, height = 0;
  std::vector<std::uint8_t> left, right;  // mono8, width * height
  algo::StereoCalibration calib;          // from the CameraInfos: K of the left, baseline from the right's P
  algo::CaptureAngles angles;
};

class ImageFeatures {
 public:
  ImageFeatures();
  ~ImageFeatures();
  // Reads the eigenspace; false with *error ("PATH: ...").
  bool init(const std::string& eigenspace_path, std::string* error);
  // The view's features (view index left 0). sector_half_width_px 0: the whole image.
  bool compute(const StereoPairView& v, const algo::CameraMount& mount, double sector_half_width_px,
               std::vector<RecordedFeature>* out, std::string* error);

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace hybridloc::mapping::detail
