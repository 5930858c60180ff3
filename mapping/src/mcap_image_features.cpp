#include "mcap_image_features.h"

#include <fstream>
#include <iterator>

#include "hybridloc/algo/pca_sift.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/algo/stereo_depth.h"
#include "hybridloc/algo/view_features.h"
#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/static_vector.h"

namespace hybridloc::mapping::detail {

// The extractor's parts: megabytes of scratch, on the heap (host code).
struct ImageFeatures::Parts {
  algo::PcaEigenspace eigenspace;
  algo::CameraSiftBuffers buffers;
  std::unique_ptr<algo::SiftExtractor> sift;
  algo::StereoDepth stereo;
  std::unique_ptr<algo::ViewFeatureExtractor> view;
  StaticVector<algo::Feature, algo::kCameraMaxKeypoints> features;
  StaticVector<std::uint16_t, algo::kCameraMaxKeypoints> keypoint_of;
  algo::ViewFeatureConfig config;
};

ImageFeatures::ImageFeatures() = default;
ImageFeatures::~ImageFeatures() = default;

bool ImageFeatures::init(const std::string& eigenspace_path, std::string* error) {
  std::ifstream f(eigenspace_path, std::ios::binary);
  if (!f) {
    *error = eigenspace_path + ": cannot open the PCA-SIFT eigenspace";
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                        std::istreambuf_iterator<char>());
  parts_ = std::make_unique<Parts>();
  if (parts_->eigenspace.load(Span<const std::uint8_t>(bytes.data(), bytes.size())) != Status::kOk) {
    *error = eigenspace_path + ": " + algo::pca_load_error_message(parts_->eigenspace.last_error());
    parts_.reset();
    return false;
  }
  // As host_sim's rendered camera: PCA-SIFT-36, at most 1000 keypoints an image, 256 features a view.
  parts_->config.sift.max_keypoints = 1000;
  parts_->config.max_features = 256;
  algo::StereoConfig stereo;
  stereo.max_range_mm = 10000.0f;
  if (parts_->config.sift.validate() != Status::kOk || parts_->stereo.set_config(stereo) != Status::kOk) {
    *error = "the feature extractor's configuration is refused";
    parts_.reset();
    return false;
  }
  parts_->sift = std::make_unique<algo::SiftExtractor>(parts_->buffers, &parts_->eigenspace);
  parts_->view = std::make_unique<algo::ViewFeatureExtractor>(*parts_->sift, parts_->stereo);
  return true;
}

bool ImageFeatures::compute(const StereoPairView& v, const algo::CameraMount& mount,
                            double sector_half_width_px, std::vector<RecordedFeature>* out,
                            std::string* error) {
  if (parts_ == nullptr) {
    *error = "no eigenspace";
    return false;
  }
  std::vector<std::uint8_t> left(v.left), right(v.right);
  GrayImageRef l(left.data(), left.size()), r(right.data(), right.size());
  if (l.set_size(static_cast<std::uint32_t>(v.width), static_cast<std::uint32_t>(v.height)) != Status::kOk ||
      r.set_size(static_cast<std::uint32_t>(v.width), static_cast<std::uint32_t>(v.height)) != Status::kOk) {
    *error = "an image of " + std::to_string(v.width) + " x " + std::to_string(v.height) + " px does not fit";
    return false;
  }
  algo::ViewFeatureConfig config = parts_->config;
  config.sector_half_width_px = sector_half_width_px;
  parts_->features.clear();
  parts_->keypoint_of.clear();
  const Status s =
      parts_->view->extract(l, r, v.calib, mount, v.angles, config, parts_->features, &parts_->keypoint_of);
  if (s != Status::kOk && s != Status::kCapacityExceeded) {
    *error = std::string("the features of the view's images: ") + status_message(s);
    return false;
  }
  const Span<const algo::Keypoint> keypoints = parts_->sift->keypoints();
  for (std::size_t j = 0; j < parts_->features.size(); ++j) {
    RecordedFeature f;
    f.feature = parts_->features[j];
    const algo::Keypoint& kp = keypoints[parts_->keypoint_of[j]];
    f.u_px = kp.x_px;
    f.v_px = kp.y_px;
    f.strength = kp.response;
    out->push_back(f);
  }
  return true;
}

}  // namespace hybridloc::mapping::detail
