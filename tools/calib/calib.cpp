// hybridloc-calib: calibrates the stereo camera from chessboard pairs and checks a calibration file.
//
//   hybridloc-calib stereo --list LIST.xml --board 9x6 --square-mm S --out CALIB.yml
//       finds the board in every pair of LIST (OpenCV FileStorage image list, left/right
//       alternating, names relative to LIST's folder), runs OpenCV's calibrateCamera per eye,
//       stereoCalibrate and stereoRectify (alpha 0), and writes the YAML the firmware reads
//       (M1 D1 M2 D2 R T R1 R2 P1 P2 Q, image_width, image_height; lengths in mm).
//   hybridloc-calib check --calib CALIB.yml --list LIST.xml --board 9x6
//       reads CALIB.yml with hybridloc's own reader (hal/stereo_calibration.h), rectifies every
//       pair with hybridloc's Rectifier, finds the board in the rectified images and prints how
//       far corresponding corners are from the same row (the rectification error), in pixels.
//   hybridloc-calib [COMMAND] --help | -h | --version    (usage / version on stdout, exit 0)
// Exit codes: 0 ok, 1 usage, 2 file or calibration errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "hybridloc/hal/rectifier.h"
#include "hybridloc/hal/stereo_calibration.h"

namespace {

using hybridloc::Span;
using hybridloc::Status;
namespace hal = hybridloc::hal;

struct Args {
  std::string command, list, out, calib;
  int board_cols = 0, board_rows = 0;
  double square_mm = 0.0;
};

void print_usage(std::FILE* f) {
  std::fprintf(
      f,
      "usage: hybridloc-calib stereo --list LIST.xml --board COLSxROWS --square-mm S --out CALIB.yml\n"
      "       hybridloc-calib check --calib CALIB.yml --list LIST.xml --board COLSxROWS\n"
      "       hybridloc-calib [COMMAND] --help | -h | --version\n");
}

int usage(const char* why) {
  std::fprintf(stderr, "hybridloc-calib: %s\n", why);
  print_usage(stderr);
  return 1;
}

bool parse_board(const std::string& s, int* cols, int* rows) {
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 || x != 'x') return false;
  if (c < 2 || r < 2 || c > 64 || r > 64) return false;
  *cols = c;
  *rows = r;
  return true;
}

// Image names of an OpenCV FileStorage image list, made absolute against the list's folder.
bool read_list(const std::string& path, std::vector<std::string>* names, std::string* error) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) {
      *error = path + ": cannot be opened as an OpenCV image list";
      return false;
    }
  } catch (const cv::Exception& e) {
    *error = path + ": not an OpenCV image list (" + e.what() + ")";
    return false;
  }
  const cv::FileNode n = fs.getFirstTopLevelNode();
  if (n.type() != cv::FileNode::SEQ) {
    *error = path + ": the first node is not a list of image names";
    return false;
  }
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  for (auto it = n.begin(); it != n.end(); ++it) names->push_back(dir + static_cast<std::string>(*it));
  if (names->empty() || names->size() % 2 != 0) {
    *error = path + ": needs left/right pairs, has " + std::to_string(names->size()) + " names";
    return false;
  }
  return true;
}

bool find_board(const cv::Mat& gray, cv::Size board, std::vector<cv::Point2f>* corners) {
  if (!cv::findChessboardCorners(gray, board, *corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(gray, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

int run_stereo(const Args& a) {
  std::vector<std::string> names;
  std::string error;
  if (!read_list(a.list, &names, &error)) {
    std::fprintf(stderr, "hybridloc-calib: %s\n", error.c_str());
    return 2;
  }
  const cv::Size board(a.board_cols, a.board_rows);
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.height; ++r) {
    for (int c = 0; c < board.width; ++c) {
      object.emplace_back(static_cast<float>(c * a.square_mm), static_cast<float>(r * a.square_mm), 0.0f);
    }
  }
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> left_pts, right_pts;
  cv::Size size;
  for (std::size_t i = 0; i < names.size(); i += 2) {
    const cv::Mat l = cv::imread(names[i], cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(names[i + 1], cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) {
      std::fprintf(stderr, "hybridloc-calib: cannot read %s or %s\n", names[i].c_str(), names[i + 1].c_str());
      return 2;
    }
    if (l.size() != r.size() || (!size.empty() && l.size() != size)) {
      std::fprintf(stderr, "hybridloc-calib: %s: image size differs from the others\n", names[i].c_str());
      return 2;
    }
    size = l.size();
    std::vector<cv::Point2f> cl, cr;
    if (!find_board(l, board, &cl) || !find_board(r, board, &cr)) {
      std::printf("pair %zu (%s): board not found in both eyes, skipped\n", i / 2 + 1, names[i].c_str());
      continue;
    }
    left_pts.push_back(cl);
    right_pts.push_back(cr);
    objects.push_back(object);
  }
  if (objects.size() < 3) {
    std::fprintf(stderr, "hybridloc-calib: the board was found in %zu pairs, at least 3 are needed\n",
                 objects.size());
    return 2;
  }
  cv::Mat M1, D1, M2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  const double rms_left = cv::calibrateCamera(objects, left_pts, size, M1, D1, rv, tv);
  const double rms_right = cv::calibrateCamera(objects, right_pts, size, M2, D2, rv, tv);
  const double rms = cv::stereoCalibrate(objects, left_pts, right_pts, M1, D1, M2, D2, size, R, T, E, F,
                                         cv::CALIB_FIX_INTRINSIC);
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(M1, D1, M2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  cv::FileStorage fs(a.out, cv::FileStorage::WRITE);
  if (!fs.isOpened()) {
    std::fprintf(stderr, "hybridloc-calib: %s: cannot be written\n", a.out.c_str());
    return 2;
  }
  fs << "image_width" << size.width << "image_height" << size.height;
  fs << "M1" << M1 << "D1" << D1 << "M2" << M2 << "D2" << D2 << "R" << R << "T" << T;
  fs << "R1" << R1 << "R2" << R2 << "P1" << P1 << "P2" << P2 << "Q" << Q;
  fs.release();
  std::printf("pairs used %zu of %zu; reprojection RMS left %.4f px, right %.4f px, stereo %.4f px\n",
              objects.size(), names.size() / 2, rms_left, rms_right, rms);
  std::printf("baseline %.3f mm, rectified focal %.3f px; written %s\n", cv::norm(T), P1.at<double>(0, 0),
              a.out.c_str());
  return 0;
}

cv::Mat rectify(const hal::EyeCalibration& eye, const cv::Mat& src, std::string* error) {
  hal::RectifyParams p;
  if (hal::rectify_params_for(eye, static_cast<std::uint32_t>(src.cols), static_cast<std::uint32_t>(src.rows),
                              &p) != Status::kOk) {
    *error = "the calibration does not fit the image size";
    return cv::Mat();
  }
  const std::size_t n = static_cast<std::size_t>(src.cols) * static_cast<std::size_t>(src.rows);
  std::vector<hal::RemapEntry> storage(n);
  hal::Rectifier r(storage.data(), n);
  if (r.build(p) != Status::kOk) {
    *error = "the Rectifier refused the calibration";
    return cv::Mat();
  }
  std::vector<std::uint8_t> in(src.datastart, src.dataend), out(n);
  hybridloc::GrayImageRef src_ref(in.data(), n), dst_ref(out.data(), n);
  (void)src_ref.set_size(static_cast<std::uint32_t>(src.cols), static_cast<std::uint32_t>(src.rows));
  if (r.apply(src_ref, dst_ref) != Status::kOk) {
    *error = "rectification failed";
    return cv::Mat();
  }
  return cv::Mat(src.rows, src.cols, CV_8U, out.data()).clone();
}

int run_check(const Args& a) {
  std::ifstream in(a.calib, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "hybridloc-calib: %s: cannot be opened\n", a.calib.c_str());
    return 2;
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  hal::StereoCalibration c;
  hal::CalibParseError e;
  const Status s = hal::parse_opencv_stereo_yaml(Span<const char>(text.data(), text.size()), &c, &e);
  if (s != Status::kOk) {
    std::fprintf(stderr, "hybridloc-calib: %s:%u: %s%s%s\n", a.calib.c_str(), e.line, e.key,
                 e.key[0] ? ": " : "", e.reason);
    return 2;
  }
  hal::RectifiedStereoGeometry g;
  (void)hal::rectified_geometry(c, 1.0, &g);
  std::printf("read by hybridloc: focal %.3f px, principal point (%.3f, %.3f) px, baseline %.3f mm\n",
              g.focal_px, g.cx_left_px, g.cy_px, g.baseline_mm);
  std::vector<std::string> names;
  std::string error;
  if (!read_list(a.list, &names, &error)) {
    std::fprintf(stderr, "hybridloc-calib: %s\n", error.c_str());
    return 2;
  }
  const cv::Size board(a.board_cols, a.board_rows);
  std::vector<double> dy_all;
  for (std::size_t i = 0; i < names.size(); i += 2) {
    const cv::Mat l = cv::imread(names[i], cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(names[i + 1], cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) {
      std::fprintf(stderr, "hybridloc-calib: cannot read %s or %s\n", names[i].c_str(), names[i + 1].c_str());
      return 2;
    }
    const cv::Mat lr = rectify(c.left, l, &error), rr = rectify(c.right, r, &error);
    if (lr.empty() || rr.empty()) {
      std::fprintf(stderr, "hybridloc-calib: %s: %s\n", names[i].c_str(), error.c_str());
      return 2;
    }
    std::vector<cv::Point2f> cl, cr;
    if (!find_board(lr, board, &cl) || !find_board(rr, board, &cr)) continue;
    double worst = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < cl.size(); ++k) {
      const double dy = std::fabs(static_cast<double>(cl[k].y) - cr[k].y);
      dy_all.push_back(dy);
      worst = std::max(worst, dy);
      sum += dy;
    }
    std::printf("pair %zu: row error mean %.3f px, max %.3f px\n", i / 2 + 1,
                sum / static_cast<double>(cl.size()), worst);
  }
  if (dy_all.empty()) {
    std::fprintf(stderr,
                 "hybridloc-calib: the board was not found in any rectified pair: nothing measured\n");
    return 2;
  }
  std::sort(dy_all.begin(), dy_all.end());
  double sum = 0.0;
  for (double d : dy_all) sum += d;
  std::printf("rectified row error over %zu corners: mean %.3f px, median %.3f px, max %.3f px\n",
              dy_all.size(), sum / static_cast<double>(dy_all.size()), dy_all[dy_all.size() / 2],
              dy_all.back());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // --help, -h, --version anywhere (`hybridloc-calib stereo --help` too): on stdout, exit 0.
  const hybridloc::ProgramOption asked = hybridloc::find_program_option(argc, argv);
  if (asked == hybridloc::ProgramOption::kHelp) {
    print_usage(stdout);
    return 0;
  }
  if (asked == hybridloc::ProgramOption::kVersion) {
    hybridloc::print_version(stdout, "hybridloc-calib", hybridloc::algo::kMapImageFormatVersion);
    return 0;
  }
  if (argc < 2) return usage("no command");
  Args a;
  a.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + k).c_str());
    const std::string v = argv[++i];
    if (k == "--list") {
      a.list = v;
    } else if (k == "--out") {
      a.out = v;
    } else if (k == "--calib") {
      a.calib = v;
    } else if (k == "--board") {
      if (!parse_board(v, &a.board_cols, &a.board_rows))
        return usage("--board takes COLSxROWS inner corners, 2..64");
    } else if (k == "--square-mm") {
      char* end = nullptr;
      a.square_mm = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(a.square_mm > 0.0) || a.square_mm > 1000.0) {
        return usage("--square-mm takes a length in (0, 1000] mm");
      }
    } else {
      return usage(("unknown option " + k).c_str());
    }
  }
  if (a.command == "stereo") {
    if (a.list.empty() || a.out.empty() || a.board_cols == 0 || a.square_mm == 0.0) {
      return usage("stereo needs --list, --board, --square-mm and --out");
    }
    return run_stereo(a);
  }
  if (a.command == "check") {
    if (a.list.empty() || a.calib.empty() || a.board_cols == 0)
      return usage("check needs --calib, --list and --board");
    return run_check(a);
  }
  return usage(("unknown command " + a.command).c_str());
}
