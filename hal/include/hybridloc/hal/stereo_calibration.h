// Stereo calibration files, read at start-up (no heap): the YAML that OpenCV writes for a stereo
// rig (cv::FileStorage after stereoCalibrate + stereoRectify: M1 D1 M2 D2 R1 R2 P1 P2, as OpenCV's
// stereo_calib sample names them; optional image_width / image_height) and the per-eye YAML of
// ROS camera_calibration (image_width, image_height, camera_matrix, distortion_coefficients,
// rectification_matrix, projection_matrix). The text comes in a byte span; the firmware reads the
// file. The result gives each eye's Rectifier parameters and the rectified geometry that stereo
// depth needs (focal length, principal point, baseline).
//
// Units: pixels for K and P; P2's fourth entry is -f * baseline in the unit of the calibration's
// translation, which hybridloc takes as millimetres (hybridloc-calib writes mm; a file made with
// another unit needs `baseline_scale_to_mm`).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/rectifier.h"

namespace hybridloc::hal {

// Distortion coefficients read: k1 k2 p1 p2 k3 (OpenCV order). A file with more (rational or thin
// prism model) is refused unless the extra ones are all zero.
inline constexpr std::size_t kCalibDistortionCoefficients = 5;
inline constexpr std::size_t kCalibMaxDistortionCoefficients = 14;  // OpenCV's largest model
// A calibration file longer than this is refused (a real one is a few kB).
inline constexpr std::size_t kCalibMaxFileBytes = 64 * 1024;

struct EyeCalibration {
  double K[9] = {};                             // camera matrix, row-major, pixels
  double D[kCalibDistortionCoefficients] = {};  // k1 k2 p1 p2 k3
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};    // rotation camera -> rectified, row-major
  double P[12] = {};                            // 3x4 projection in the rectified frame, row-major
  std::uint32_t width_px = 0;                   // 0 when the file does not say
  std::uint32_t height_px = 0;
};

struct StereoCalibration {
  EyeCalibration left;
  EyeCalibration right;
};

// Where a parse failed: a short reason (static text, never null after a failure) and the 1-based
// line (0 when the problem is not on one line, e.g. a missing key).
struct CalibParseError {
  const char* reason = "";
  const char* key = "";  // the key concerned, or ""
  std::uint32_t line = 0;
};

// OpenCV stereo YAML. kParseError for malformed text, a missing key, a matrix of the wrong size,
// a non-number; kOutOfRange for a distortion model beyond k1..k3 with non-zero extra terms;
// kInvalidArgument for an empty span; kCapacityExceeded for a file over kCalibMaxFileBytes.
// Then validate_stereo_calibration().
Status parse_opencv_stereo_yaml(Span<const char> text, StereoCalibration* out, CalibParseError* error);

// One eye of ROS camera_calibration's YAML (left and right come in two files).
Status parse_ros_camera_yaml(Span<const char> text, EyeCalibration* out, CalibParseError* error);

// Checks what a rectified pair needs: finite values, positive focal lengths, orthonormal R, both
// P with the same focal lengths and row of the principal point, a left P with no translation and
// a right P with a horizontal one (P2[3] < 0: the right eye to the right), equal image sizes.
// kInvalidArgument with error->reason set otherwise.
Status validate_stereo_calibration(const StereoCalibration& calib, CalibParseError* error);

// The Rectifier's parameters for one eye: source camera K, D; R; the rectified camera from P.
// width/height from the file, or `width_px`/`height_px` when the file gave none (0: keep the file's).
Status rectify_params_for(const EyeCalibration& eye, std::uint32_t width_px, std::uint32_t height_px,
                          RectifyParams* out);

// The rectified stereo geometry of a validated calibration.
struct RectifiedStereoGeometry {
  double focal_px = 0.0;     // fx of the rectified eyes
  double cx_left_px = 0.0;   // principal point of the rectified left eye
  double cx_right_px = 0.0;  // of the right eye (differs from the left with a non-zero alpha)
  double cy_px = 0.0;
  double baseline_mm = 0.0;  // distance between the eyes' centres
};
Status rectified_geometry(const StereoCalibration& calib, double baseline_scale_to_mm,
                          RectifiedStereoGeometry* out);

}  // namespace hybridloc::hal
