// RenderedCamera (rendered_camera.h): render, SIFT, stereo depth, per pan direction; and the
// observation that joins its features with the lasers' scan.
#include "hybridloc/sim/rendered_camera.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#ifndef HYBRIDLOC_PCA_EIGENSPACE_PATH
#define HYBRIDLOC_PCA_EIGENSPACE_PATH "data/pca_sift/eigenspace.bin"
#endif

namespace hybridloc::sim {
namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::string default_eigenspace_path() {
  return HYBRIDLOC_PCA_EIGENSPACE_PATH;
}

bool make_rendered_rig(const World& world, const std::string& textures_dir,
                       const std::string& eigenspace_path, RenderedRig* rig, std::string* error) {
  if (!load_textures(world, textures_dir, &rig->textures, error)) return false;
  rig->renderer = std::make_unique<Renderer>(world, rig->textures);
  rig->camera = std::make_unique<RenderedCamera>(*rig->renderer);
  return rig->camera->init(eigenspace_path.empty() ? default_eigenspace_path() : eigenspace_path, error);
}

RenderedCamera::RenderedCamera(const Renderer& renderer, const RenderedCameraConfig& config)
    : renderer_(&renderer), config_(config) {}

RenderedCamera::~RenderedCamera() = default;

bool RenderedCamera::init(const std::string& eigenspace_path, std::string* error) {
  std::string local;
  std::string& err = error != nullptr ? *error : local;
  ready_ = false;
  std::ifstream f(eigenspace_path, std::ios::binary);
  if (!f) {
    err = eigenspace_path + ": cannot open the PCA-SIFT eigenspace";
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                        std::istreambuf_iterator<char>());
  eigenspace_ = std::make_unique<algo::PcaEigenspace>();
  if (eigenspace_->load(Span<const std::uint8_t>(bytes.data(), bytes.size())) != Status::kOk) {
    err = eigenspace_path + ": " + algo::pca_load_error_message(eigenspace_->last_error());
    return false;
  }
  const CameraSpec& cam = renderer_->world().camera;
  if (static_cast<std::size_t>(cam.image_width_px) > algo::kCameraMaxWidthPx ||
      static_cast<std::size_t>(cam.image_height_px) > algo::kCameraMaxHeightPx) {
    err = "rendered camera: images of " + std::to_string(cam.image_width_px) + " x " +
          std::to_string(cam.image_height_px) + " px are larger than the feature extractor's " +
          std::to_string(algo::kCameraMaxWidthPx) + " x " + std::to_string(algo::kCameraMaxHeightPx);
    return false;
  }
  config_.sift.max_keypoints = static_cast<std::uint32_t>(std::max(1, config_.max_keypoints_per_image));
  if (config_.sift.validate() != Status::kOk) {
    err = "rendered camera: invalid SIFT parameters";
    return false;
  }
  config_.stereo.max_range_mm = static_cast<float>(cam.max_range_mm);
  stereo_ = std::make_unique<algo::StereoDepth>();
  if (stereo_->set_config(config_.stereo) != Status::kOk) {
    err = "rendered camera: invalid stereo parameters";
    return false;
  }
  buffers_ = std::make_unique<algo::CameraSiftBuffers>();
  sift_ = std::make_unique<algo::SiftExtractor>(*buffers_, eigenspace_.get());
  view_ = std::make_unique<algo::ViewFeatureExtractor>(*sift_, *stereo_);
  view_features_ = std::make_unique<StaticVector<algo::Feature, algo::kCameraMaxKeypoints>>();
  view_keypoints_ = std::make_unique<StaticVector<std::uint16_t, algo::kCameraMaxKeypoints>>();
  ready_ = true;
  return true;
}

Status RenderedCamera::observe_features(const algo::Pose2& robot_in_world, std::uint64_t noise_seed,
                                        std::vector<algo::Feature>* out, std::vector<FeatureTruth>* truth) {
  if (out == nullptr) return Status::kInvalidArgument;
  out->clear();
  if (truth != nullptr) truth->clear();
  if (!ready_) return Status::kInvalidArgument;
  const CameraSpec& cam = renderer_->world().camera;
  const int directions = std::max(1, cam.directions);
  const double sector_px = cam.focal_px * std::tan(algo::kPi / directions);
  algo::StereoCalibration calib;
  calib.focal_px = cam.focal_px;
  calib.cx_px = cam.cx_px;
  calib.cy_px = cam.cy_px;
  calib.baseline_mm = cam.baseline_mm;
  algo::CameraMount mount;
  mount.height_mm = cam.height_mm;
  RenderOptions options;
  options.seed = noise_seed;
  algo::ViewFeatureConfig view;
  view.sift = config_.sift;
  view.sector_half_width_px = sector_px;
  view.max_features = static_cast<std::size_t>(std::max(0, config_.max_features_per_direction));
  for (int k = 0; k < directions; ++k) {
    double t0 = thread_cpu_ms();
    renderer_->render_eye(robot_in_world, k, Eye::kLeft, options, &left_);
    renderer_->render_eye(robot_in_world, k, Eye::kRight, options, &right_);
    double t1 = thread_cpu_ms();
    timing_.render_ms += t1 - t0;
    timing_.images += 2;
    GrayImageRef left(left_.gray.data(), left_.gray.size()), right(right_.gray.data(), right_.gray.size());
    (void)left.set_size(static_cast<std::uint32_t>(left_.width_px),
                        static_cast<std::uint32_t>(left_.height_px));
    (void)right.set_size(static_cast<std::uint32_t>(right_.width_px),
                         static_cast<std::uint32_t>(right_.height_px));
    algo::CaptureAngles angles;
    angles.pan_rad = 2.0 * algo::kPi * k / directions;
    view_features_->clear();
    view_keypoints_->clear();
    HL_TRY(view_->extract(left, right, calib, mount, angles, view, *view_features_, &*view_keypoints_));
    timing_.features_ms += thread_cpu_ms() - t1;
    timing_.keypoints += static_cast<int>(view_->counts().keypoints);
    timing_.in_sector += static_cast<int>(view_->counts().in_sector);
    const Span<const algo::Keypoint> keypoints = sift_->keypoints();
    for (std::size_t j = 0; j < view_features_->size(); ++j) {
      out->push_back((*view_features_)[j]);
      if (truth != nullptr) {
        const algo::Keypoint& kp = keypoints[(*view_keypoints_)[j]];
        const int x = std::clamp(static_cast<int>(std::lround(kp.x_px)), 0, left_.width_px - 1);
        const int y = std::clamp(static_cast<int>(std::lround(kp.y_px)), 0, left_.height_px - 1);
        truth->push_back(FeatureTruth{left_.object_at(x, y), -1, k, kp.response});
      }
    }
    timing_.features += static_cast<int>(view_features_->size());
  }
  return Status::kOk;
}

Status observe_rendered(const Simulator& sim, RenderedCamera& camera, const algo::Pose2& robot_in_world,
                        algo::Rng& rng, algo::Observation* obs, std::vector<FeatureTruth>* truth) {
  if (obs == nullptr) return Status::kInvalidArgument;
  obs->features.clear();
  obs->scan_mm.clear();
  std::vector<algo::Feature> features;
  std::vector<FeatureTruth> all_truth;
  HL_TRY(camera.observe_features(robot_in_world, rng.next_u64(), &features,
                                 truth != nullptr ? &all_truth : nullptr));
  if (truth != nullptr) truth->clear();
  Status status = Status::kOk;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (obs->features.push_back(features[i]) != Status::kOk) {
      status = Status::kCapacityExceeded;
      break;
    }
    if (truth != nullptr) truth->push_back(all_truth[i]);
  }
  for (const algo::Point2& p : sim.scan(robot_in_world, rng)) {
    if (obs->scan_mm.push_back(p) != Status::kOk) {
      status = Status::kCapacityExceeded;
      break;
    }
  }
  return status;
}

}  // namespace hybridloc::sim
