// CameraPipeline: the service's path from a stereo camera's frames to scene features. At boot it
// loads the PCA-SIFT eigenspace (the one the map's descriptors were made with) and, for a camera
// that delivers raw images, reads the stereo calibration (OpenCV or ROS YAML, hal/stereo_calibration.h)
// and builds both eyes' rectification maps; a camera that already delivers rectified images (the
// simulated one) gives its rectified geometry instead. One view: capture a frame (waiting at most
// the timeout), rectify it, and take the view's features in {R} for the reached pan/tilt angles
// (algo/view_features.h). Everything is inside the object (about 15 MB: static storage).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/pca_sift.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/algo/sift_config.h"
#include "hybridloc/algo/stereo_depth.h"
#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/algo/view_features.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/image.h"
#include "hybridloc/hal/rectifier.h"
#include "hybridloc/hal/stereo_calibration.h"
#include "hybridloc/hal/stereo_camera.h"

namespace hybridloc::firmware {

// The eye size the firmware handles (the feature extractor's capacity).
inline constexpr std::size_t kEyeMaxWidthPx = algo::kCameraMaxWidthPx;
inline constexpr std::size_t kEyeMaxHeightPx = algo::kCameraMaxHeightPx;
inline constexpr std::size_t kCameraReasonCapacity = 192;  // why the camera path is not ready, incl. the zero

// What the board says about its camera.
struct CameraSetup {
  algo::CameraMount mount;  // where the pan/tilt head and the left eye sit on the robot
  // A camera that delivers rectified images: their geometry (focal_px > 0). Otherwise 0 and the
  // calibration text is needed.
  algo::StereoCalibration rectified;
  std::uint8_t directions = 8;   // pan directions of a sweep: each view keeps its sector
  float max_range_mm = 6000.0f;  // stereo points farther from the eye are dropped
};

struct CameraPipelineCounters {
  std::uint32_t frames = 0;          // frames captured and used
  std::uint32_t capture_errors = 0;  // captures that failed (timeout, unplugged, short frames, ...)
  std::uint32_t refused_frames = 0;  // frames of the wrong size, or that the feature step refused
  std::uint32_t keypoints = 0;       // SIFT keypoints of the last view
  std::uint32_t features = 0;        // features of the last view
};

class CameraPipeline {
 public:
  CameraPipeline() : sift_(sift_buffers_, &eigenspace_), view_(sift_, stereo_) {}
  CameraPipeline(const CameraPipeline&) = delete;
  CameraPipeline& operator=(const CameraPipeline&) = delete;

  // `eigenspace`: the eigenspace file's bytes. `calibration`: the calibration file's text (empty
  // when the camera delivers rectified images, setup.rectified). The eye size is the calibration's
  // (or, for rectified images, the first frame's). On failure ready() is false and reason() says why;
  // calling init again retries.
  Status init(Span<const std::uint8_t> eigenspace, Span<const char> calibration, const CameraSetup& setup);
  bool ready() const { return ready_; }
  const char* reason() const { return reason_; }

  // One view at the reached angles: appends its features to `out` (kCapacityExceeded when it filled:
  // what fitted is kept). Errors: the camera's (kTimeout, kDeviceUnavailable, ...), kInvalidArgument
  // when not ready, kBufferTooSmall for an eye larger than kEyeMaxWidthPx x kEyeMaxHeightPx, or not
  // the calibrated size.
  // `keypoint_of` (optional, the record mode's): per appended feature its keypoint's index in
  // keypoints().
  Status view(hal::StereoCamera& camera, double pan_rad, double tilt_rad, std::uint32_t timeout_ms,
              VectorRef<algo::Feature>& out, VectorRef<std::uint16_t>* keypoint_of = nullptr);
  // view() in two steps, so that the mount can move on between them: capture() takes the frame (the
  // camera's errors, kInvalidArgument when not ready); extract() rectifies it and appends its features
  // (the other errors of view()).
  Status capture(hal::StereoCamera& camera, std::uint32_t timeout_ms);
  Status extract(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out,
                 VectorRef<std::uint16_t>* keypoint_of = nullptr);
  // The last view's SIFT keypoints and the rectified pair it was taken from (valid until the next view).
  Span<const algo::Keypoint> keypoints() const { return sift_.keypoints(); }
  const hal::StereoFrameRef& last_frame() const {
    if (rectify_) return rectified_;
    return raw_;
  }

  const CameraPipelineCounters& counters() const { return counters_; }
  const algo::StereoCalibration& geometry() const { return geometry_; }
  bool rectifies() const { return rectify_; }

 private:
  Status refuse(Status s, const char* what, const char* detail = "");

  algo::PcaEigenspace eigenspace_;
  algo::CameraSiftBuffers sift_buffers_;
  algo::SiftExtractor sift_;
  algo::StereoDepth stereo_;
  algo::ViewFeatureExtractor view_;
  algo::ViewFeatureConfig view_config_;
  hal::StereoFrame<kEyeMaxWidthPx, kEyeMaxHeightPx> raw_;
  hal::StereoFrame<kEyeMaxWidthPx, kEyeMaxHeightPx> rectified_;
  hal::StaticRectifier<kEyeMaxWidthPx, kEyeMaxHeightPx> rectify_left_;
  hal::StaticRectifier<kEyeMaxWidthPx, kEyeMaxHeightPx> rectify_right_;
  hal::StereoCalibration calibration_;  // the last calibration file parsed
  algo::StereoCalibration geometry_;
  algo::CameraMount mount_;
  bool rectify_ = false;
  bool ready_ = false;
  char reason_[kCameraReasonCapacity] = "not initialized";
  CameraPipelineCounters counters_;
};

}  // namespace hybridloc::firmware
