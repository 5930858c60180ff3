// Stereo calibration YAML (OpenCV FileStorage and ROS camera_calibration): known values read
// back exactly, the Rectifier parameters and rectified geometry derived from them, and named
// refusals of malformed files.
#include "hybridloc/hal/stereo_calibration.h"

#include <cstdio>
#include <cstring>
#include <string>

#include "hybridloc/hal/rectifier.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

// What cv::FileStorage writes after stereoCalibrate + stereoRectify (OpenCV's stereo_calib names).
const char kOpenCvYaml[] =
    "%YAML:1.0\n"
    "---\n"
    "image_width: 640\n"
    "image_height: 480\n"
    "M1: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 5.3480326845051309e+02, 0., 3.3568306570920819e+02, 0.,\n"
    "       5.3480326845051309e+02, 2.4066800011501045e+02, 0., 0., 1. ]\n"
    "D1: !!opencv-matrix\n"
    "   rows: 1\n"
    "   cols: 5\n"
    "   dt: d\n"
    "   data: [ -2.7e-01, 1.2e-01, 1.0e-03, -2.0e-04, -3.0e-02 ]\n"
    "M2: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 5.36e+02, 0., 3.26e+02, 0., 5.36e+02, 2.49e+02, 0., 0., 1. ]\n"
    "D2: !!opencv-matrix\n"
    "   rows: 1\n"
    "   cols: 8\n"
    "   dt: d\n"
    "   data: [ -2.8e-01, 9.0e-02, 0., 0., 0., 0., 0., 0. ]\n"
    "R1: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 1., 0., 0., 0., 0.6, -0.8, 0., 0.8, 0.6 ]\n"
    "R2: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 0., -1., 0., 1., 0., 0., 0., 0., 1. ]\n"
    "P1: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 4\n"
    "   dt: d\n"
    "   data: [ 4.2e+02, 0., 3.1e+02, 0., 0., 4.2e+02, 2.4e+02, 0., 0., 0., 1., 0. ]\n"
    "P2: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 4\n"
    "   dt: d\n"
    "   data: [ 4.2e+02, 0., 3.1e+02, -5.04e+04, 0., 4.2e+02, 2.4e+02, 0., 0., 0., 1., 0. ]\n";

// One eye as ROS camera_calibration writes it (ost.yaml, right eye).
const char kRosYaml[] =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_name: narrow_stereo/right\n"
    "camera_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [536.0, 0.0, 326.0, 0.0, 536.0, 249.0, 0.0, 0.0, 1.0]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n"
    "  rows: 1\n"
    "  cols: 5\n"
    "  data: [-0.28, 0.09, 0.0, 0.0, 0.0]\n"
    "rectification_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
    "projection_matrix:\n"
    "  rows: 3\n"
    "  cols: 4\n"
    "  data: [420.0, 0.0, 310.0, -50400.0, 0.0, 420.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n";

Span<const char> text_of(const std::string& s) {
  return Span<const char>(s.data(), s.size());
}

// kOpenCvYaml with the first `from` replaced by `to`.
std::string edited(const char* from, const char* to) {
  std::string s = kOpenCvYaml;
  const std::size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, std::strlen(from), to);
  return s;
}

}  // namespace

TEST_GROUP(StereoCalibration){};

TEST(StereoCalibration, OpenCvStereoYamlIsReadToTheLastDigit) {
  StereoCalibration c;
  CalibParseError e;
  const std::string s = kOpenCvYaml;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(parse_opencv_stereo_yaml(text_of(s), &c, &e)));
  DOUBLES_EQUAL(534.80326845051309, c.left.K[0], 1e-11);
  DOUBLES_EQUAL(335.68306570920819, c.left.K[2], 1e-11);
  DOUBLES_EQUAL(240.66800011501045, c.left.K[5], 1e-11);
  DOUBLES_EQUAL(1.0, c.left.K[8], 0.0);
  DOUBLES_EQUAL(-0.27, c.left.D[0], 1e-15);
  DOUBLES_EQUAL(-0.03, c.left.D[4], 1e-15);
  DOUBLES_EQUAL(-0.28, c.right.D[0], 1e-15);  // 8 coefficients, the rational ones zero
  DOUBLES_EQUAL(0.0, c.right.D[4], 0.0);
  DOUBLES_EQUAL(-0.8, c.left.R[5], 1e-15);
  DOUBLES_EQUAL(-50400.0, c.right.P[3], 1e-9);
  LONGS_EQUAL(640, c.left.width_px);
  LONGS_EQUAL(480, c.right.height_px);

  RectifiedStereoGeometry g;
  CHECK(rectified_geometry(c, 1.0, &g) == Status::kOk);
  DOUBLES_EQUAL(420.0, g.focal_px, 1e-12);
  DOUBLES_EQUAL(310.0, g.cx_left_px, 1e-12);
  DOUBLES_EQUAL(240.0, g.cy_px, 1e-12);
  DOUBLES_EQUAL(120.0, g.baseline_mm, 1e-9);              // 50400 / 420
  CHECK(rectified_geometry(c, 10.0, &g) == Status::kOk);  // a file in centimetres
  DOUBLES_EQUAL(1200.0, g.baseline_mm, 1e-9);
}

TEST(StereoCalibration, EachEyeGivesItsRectifierParameters) {
  StereoCalibration c;
  const std::string s = kOpenCvYaml;
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, nullptr) == Status::kOk);
  RectifyParams p;
  CHECK(rectify_params_for(c.left, 0, 0, &p) == Status::kOk);
  DOUBLES_EQUAL(534.80326845051309, p.camera.fx_px, 1e-11);
  DOUBLES_EQUAL(240.66800011501045, p.camera.cy_px, 1e-11);
  DOUBLES_EQUAL(-0.27, p.distortion.k1, 1e-15);
  DOUBLES_EQUAL(-0.03, p.distortion.k3, 1e-15);
  DOUBLES_EQUAL(0.8, p.R_rect_from_cam[7], 1e-15);
  DOUBLES_EQUAL(420.0, p.rectified.fx_px, 1e-12);
  DOUBLES_EQUAL(310.0, p.rectified.cx_px, 1e-12);
  LONGS_EQUAL(640, p.width_px);
  // The camera delivering another size than the one calibrated is refused.
  CHECK(rectify_params_for(c.left, 320, 240, &p) == Status::kInvalidArgument);
  // The parameters are accepted by the Rectifier.
  static RemapEntry storage[640 * 480];
  Rectifier r(storage, 640 * 480);
  CHECK(rectify_params_for(c.left, 0, 0, &p) == Status::kOk);
  CHECK(r.build(p) == Status::kOk);
}

TEST(StereoCalibration, RosCameraYamlGivesTheSameEye) {
  EyeCalibration ros;
  CalibParseError e;
  const std::string s = kRosYaml;
  CHECK(parse_ros_camera_yaml(text_of(s), &ros, &e) == Status::kOk);
  StereoCalibration c;
  const std::string cv = kOpenCvYaml;
  CHECK(parse_opencv_stereo_yaml(text_of(cv), &c, nullptr) == Status::kOk);
  for (int i = 0; i < 9; ++i) DOUBLES_EQUAL(c.right.K[i], ros.K[i], 1e-12);
  for (int i = 0; i < 5; ++i) DOUBLES_EQUAL(c.right.D[i], ros.D[i], 1e-15);
  for (int i = 0; i < 9; ++i) DOUBLES_EQUAL(c.right.R[i], ros.R[i], 1e-15);
  for (int i = 0; i < 12; ++i) DOUBLES_EQUAL(c.right.P[i], ros.P[i], 1e-9);
  LONGS_EQUAL(640, ros.width_px);
}

TEST(StereoCalibration, AMissingMatrixIsNamed) {
  StereoCalibration c;
  CalibParseError e;
  const std::string s = edited("R2:", "Q:");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  STRCMP_EQUAL("missing key", e.reason);
  STRCMP_EQUAL("R2", e.key);
}

TEST(StereoCalibration, AMatrixOfTheWrongSizeIsRefusedWithItsLine) {
  StereoCalibration c;
  CalibParseError e;
  const std::string s = edited("0., 0.8, 0.6 ]", "0., 0.8 ]");  // R1 with 8 values
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  STRCMP_EQUAL("matrix of the wrong size", e.reason);
  STRCMP_EQUAL("R1", e.key);
  LONGS_EQUAL(26, e.line);  // the line of "R1:"
}

TEST(StereoCalibration, GarbageNumbersAndOpenListsAreRefused) {
  StereoCalibration c;
  CalibParseError e;
  std::string s = edited("-2.7e-01", "-2.7e-01x");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  STRCMP_EQUAL("not a finite decimal number in 'data'", e.reason);
  s = edited("-2.7e-01", ".nan");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  s = edited("-2.7e-01", "1e999");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  s = edited("-3.0e-02 ]", "-3.0e-02");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  // A file cut in the middle of P2.
  s = kOpenCvYaml;
  s.resize(s.size() - 20);
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kParseError);
  STRCMP_EQUAL("P2", e.key);
  CHECK(parse_opencv_stereo_yaml(Span<const char>(), &c, &e) == Status::kInvalidArgument);
}

TEST(StereoCalibration, ARationalDistortionModelIsRefused) {
  StereoCalibration c;
  CalibParseError e;
  const std::string s = edited("9.0e-02, 0., 0., 0., 0., 0., 0.", "9.0e-02, 0., 0., 0., 0.2, 0., 0.");
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kOutOfRange);
  STRCMP_EQUAL("D2", e.key);
}

TEST(StereoCalibration, APairThatIsNotRectifiedHorizontallyIsRefused) {
  StereoCalibration c;
  CalibParseError e;
  std::string s = edited("3.1e+02, -5.04e+04", "3.1e+02, 5.04e+04");  // right eye on the left
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kInvalidArgument);
  s = edited("-5.04e+04, 0., 4.2e+02, 2.4e+02", "-5.04e+04, 0., 4.2e+02, 2.5e+02");  // rows differ
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kInvalidArgument);
  STRCMP_EQUAL("the eyes' rectified focal lengths or rows differ", e.reason);
  s = edited("0., 0.6, -0.8", "0., 0.7, -0.8");  // R1 not a rotation
  CHECK(parse_opencv_stereo_yaml(text_of(s), &c, &e) == Status::kInvalidArgument);
  STRCMP_EQUAL("rectification matrix not a rotation", e.reason);
}

TEST(StereoCalibration, TheCalibrationOfTheSharedChessboardSetRectifiesBothEyes) {
  // docs/calibration.md: made by hybridloc-calib from ../shared/data/calib (13 pairs, 9x6 board).
  const std::string path = std::string(HYBRIDLOC_SOURCE_DIR) + "/docs/calib/stereo-calib-sample.yml";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  CHECK_TEXT(f != nullptr, path.c_str());
  static char buf[kCalibMaxFileBytes];
  const std::size_t n = std::fread(buf, 1, sizeof buf, f);
  std::fclose(f);
  StereoCalibration c;
  CalibParseError e;
  CHECK_TEXT(parse_opencv_stereo_yaml(Span<const char>(buf, n), &c, &e) == Status::kOk, e.reason);
  RectifiedStereoGeometry g;
  CHECK(rectified_geometry(c, 1.0, &g) == Status::kOk);
  // The figures hybridloc-calib printed for this set (docs/calibration.md).
  DOUBLES_EQUAL(83.622, g.baseline_mm, 0.001);
  static RemapEntry storage[640 * 480];
  Rectifier r(storage, 640 * 480);
  RectifyParams p;
  CHECK(rectify_params_for(c.left, 0, 0, &p) == Status::kOk);
  CHECK(r.build(p) == Status::kOk);
  CHECK(r.outside_px() < 640 * 480 / 10);
  CHECK(rectify_params_for(c.right, 0, 0, &p) == Status::kOk);
  CHECK(r.build(p) == Status::kOk);
  CHECK(r.outside_px() < 640 * 480 / 10);
}
