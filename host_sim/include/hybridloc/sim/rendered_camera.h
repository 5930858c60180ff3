// The camera from pixels: for each pan direction, render the stereo pair (renderer.h) and take its
// scene features with the firmware's own view pipeline (algo/view_features.h: PCA-SIFT keypoints of
// the left image inside the direction's sector, their stereo 3D points in the robot frame, the
// strongest first). Each feature is labelled with the object the object-id image shows at its
// keypoint (the mapper's labelling). Used by the map builder and the experiments with
// `--camera rendered`, and by tests. Host code (the algorithms underneath are the firmware's).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/algo/stereo_depth.h"
#include "hybridloc/algo/view_features.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

struct RenderedCameraConfig {
  algo::SiftParams sift;                 // defaults: PCA-SIFT-36, no doubled first octave
  algo::StereoConfig stereo;             // max_range_mm is set from CameraSpec::max_range_mm
  int max_keypoints_per_image = 1000;    // SIFT's cap, strongest first
  int max_features_per_direction = 256;  // kept after the sector and stereo checks, strongest first
};

// Time spent, summed over calls (CPU time of this thread, ms).
struct RenderedCameraTiming {
  double render_ms = 0.0;
  double features_ms = 0.0;  // SIFT and stereo
  int images = 0;            // rendered eyes
  int keypoints = 0;         // SIFT keypoints in left images
  int in_sector = 0;         // of those, inside their direction's sector
  int features = 0;          // with a stereo match, kept
};

// The repository's PCA-SIFT eigenspace (data/pca_sift/eigenspace.bin in the source tree).
std::string default_eigenspace_path();

class RenderedCamera {
 public:
  RenderedCamera(const Renderer& renderer, const RenderedCameraConfig& config = RenderedCameraConfig());
  ~RenderedCamera();

  // Reads the eigenspace file and checks the configuration. False with *error on failure.
  bool init(const std::string& eigenspace_path, std::string* error);

  // Scene features of all pan directions at robot_in_world, in the robot frame. truth (when
  // given) gets, per feature, the object shown at its keypoint (-1 none), -1 as the feature
  // index, the direction and the keypoint's SIFT response. noise_seed: the images' gray noise.
  // kInvalidArgument before init().
  Status observe_features(const algo::Pose2& robot_in_world, std::uint64_t noise_seed,
                          std::vector<algo::Feature>* out, std::vector<FeatureTruth>* truth = nullptr);

  const RenderedCameraTiming& timing() const { return timing_; }
  const Renderer& renderer() const { return *renderer_; }
  // Another scene of the same camera (experiment 2's edited world); it must outlive its use.
  void set_renderer(const Renderer& renderer) { renderer_ = &renderer; }

 private:
  const Renderer* renderer_;
  RenderedCameraConfig config_;
  std::unique_ptr<algo::PcaEigenspace> eigenspace_;
  std::unique_ptr<algo::CameraSiftBuffers> buffers_;
  std::unique_ptr<algo::SiftExtractor> sift_;
  std::unique_ptr<algo::StereoDepth> stereo_;
  std::unique_ptr<algo::ViewFeatureExtractor> view_;
  std::unique_ptr<StaticVector<algo::Feature, algo::kCameraMaxKeypoints>> view_features_;
  std::unique_ptr<StaticVector<std::uint16_t, algo::kCameraMaxKeypoints>> view_keypoints_;
  RenderedView left_, right_;
  RenderedCameraTiming timing_;
  bool ready_ = false;
};

// Scene features from the rendered camera and the scan from the simulator's lasers, into the
// localizer's observation (kCapacityExceeded if something did not fit; what fitted is kept).
Status observe_rendered(const Simulator& sim, RenderedCamera& camera, const algo::Pose2& robot_in_world,
                        algo::Rng& rng, algo::Observation* obs, std::vector<FeatureTruth>* truth = nullptr);

// A world's rendered camera with what it needs, made together by make_rendered_rig(): the world's
// pictures, its renderer and the camera with the eigenspace read. The world must outlive it.
struct RenderedRig {
  TextureSet textures;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<RenderedCamera> camera;
};

// textures_dir and eigenspace_path: "" for the defaults (load_textures(), default_eigenspace_path()).
// False with *error when a picture or the eigenspace cannot be read.
bool make_rendered_rig(const World& world, const std::string& textures_dir,
                       const std::string& eigenspace_path, RenderedRig* rig, std::string* error);

}  // namespace hybridloc::sim
