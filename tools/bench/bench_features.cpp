// hybridloc-bench features: times SIFT extraction (ours, and OpenCV 4 SIFT as the peer when built
// with OpenCV) on the same images in one run, one thread, and counts correct matches graf1 -> graf3
// (ratio test 0.8, H1to3p reprojection <= 3 px) for each descriptor. Prints a table, the footprint of
// the feature buffers, and writes JSON (--json OUT). Images: graf1, graf3, box_in_scene from the shared
// data, plus any --image NAME=PATH (e.g. a rendered home image).
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/sim/picture_file.h"

#if defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#endif

namespace hybridloc::bench {

namespace {

// Thread CPU time: the machine is shared, so wall time would count other processes' slices.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
  }
};
using algo::DescriptorKind;

// Host workspace: graf doubled (1600 x 1280) and aloe (1282 x 1110) fit.
using HostSiftBuffers = algo::SiftBuffers<2600, 2240, 16384>;

double ms_since(Clock::time_point t0) {
  return Clock::now() - t0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Homography {
  double h[9] = {};
  bool map(double x, double y, double* ox, double* oy) const {
    const double w = h[6] * x + h[7] * y + h[8];
    if (std::fabs(w) < 1e-12) return false;
    *ox = (h[0] * x + h[1] * y + h[2]) / w;
    *oy = (h[3] * x + h[4] * y + h[5]) / w;
    return true;
  }
};

// The 9 numbers of <data>...</data> in OpenCV's FileStorage XML.
bool read_homography(const std::string& path, Homography* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::size_t a = text.find("<data>");
  const std::size_t b = text.find("</data>");
  if (a == std::string::npos || b == std::string::npos || b < a) {
    *error = path + ": no <data> element";
    return false;
  }
  std::stringstream nums(text.substr(a + 6, b - a - 6));
  for (double& v : out->h)
    if (!(nums >> v)) {
      *error = path + ": fewer than 9 numbers in <data>";
      return false;
    }
  return true;
}

struct Point {
  float x, y;
};

// Ratio-test matches (nearest / second nearest < ratio, on L2 distances) of a to b.
template <typename D>
std::vector<std::pair<int, int>> ratio_matches(const std::vector<D>& a, const std::vector<D>& b,
                                               float ratio) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    float d1 = 1e30f, d2 = 1e30f;
    int best = -1;
    for (std::size_t j = 0; j < b.size(); ++j) {
      float s = 0.0f;
      for (std::size_t k = 0; k < sizeof(D) / sizeof(float); ++k) {
        const float d = a[i].v[k] - b[j].v[k];
        s += d * d;
      }
      if (s < d1) {
        d2 = d1;
        d1 = s;
        best = static_cast<int>(j);
      } else if (s < d2) {
        d2 = s;
      }
    }
    if (best >= 0 && d1 < ratio * ratio * d2) out.emplace_back(static_cast<int>(i), best);
  }
  return out;
}

int count_correct(const std::vector<std::pair<int, int>>& matches, const std::vector<Point>& a,
                  const std::vector<Point>& b, const Homography& h, double max_px) {
  int n = 0;
  for (const auto& m : matches) {
    double x = 0, y = 0;
    if (!h.map(a[static_cast<std::size_t>(m.first)].x, a[static_cast<std::size_t>(m.first)].y, &x, &y))
      continue;
    if (std::hypot(x - b[static_cast<std::size_t>(m.second)].x,
                   y - b[static_cast<std::size_t>(m.second)].y) <= max_px)
      ++n;
  }
  return n;
}

struct Image {
  std::string name, path;
  sim::Picture picture;
};

struct OursRun {
  double ms = 0;
  std::vector<Point> points;
  std::vector<algo::Descriptor> pca;
  std::vector<algo::Sift128Descriptor> sift;
  algo::SiftCounters counters;
  std::string error;
};

OursRun run_ours(const sim::Picture& pic, const algo::SiftParams& params, algo::SiftExtractor& sift,
                 int reps) {
  OursRun r;
  std::vector<std::uint8_t> pixels = pic.gray;
  GrayImageRef image(pixels.data(), pixels.size());
  (void)image.set_size(static_cast<std::uint32_t>(pic.width_px), static_cast<std::uint32_t>(pic.height_px));
  std::vector<double> times;
  for (int k = 0; k < reps; ++k) {
    const auto t0 = Clock::now();
    const Status s = sift.extract(image, params);
    times.push_back(ms_since(t0));
    if (s != Status::kOk) {
      r.error = status_message(s);
      return r;
    }
  }
  r.ms = median(times);
  r.counters = sift.counters();
  for (const algo::Keypoint& kp : sift.keypoints()) r.points.push_back(Point{kp.x_px, kp.y_px});
  for (const algo::Descriptor& d : sift.pca36()) r.pca.push_back(d);
  for (const algo::Sift128Descriptor& d : sift.sift128()) r.sift.push_back(d);
  return r;
}

#if defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
struct CvRun {
  double ms = 0;
  std::vector<Point> points;
  std::vector<algo::Sift128Descriptor> desc;
};

CvRun run_opencv(const sim::Picture& pic, int reps) {
  CvRun r;
  cv::Mat img(pic.height_px, pic.width_px, CV_8UC1, const_cast<std::uint8_t*>(pic.gray.data()));
  cv::setNumThreads(1);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  std::vector<double> times;
  for (int k = 0; k < reps; ++k) {
    kps.clear();
    const auto t0 = Clock::now();
    sift->detectAndCompute(img, cv::noArray(), kps, desc);
    times.push_back(ms_since(t0));
  }
  r.ms = median(times);
  for (std::size_t i = 0; i < kps.size(); ++i) {
    r.points.push_back(Point{kps[i].pt.x, kps[i].pt.y});
    algo::Sift128Descriptor d;
    for (int k = 0; k < 128; ++k) d.v[k] = desc.at<float>(static_cast<int>(i), k);
    r.desc.push_back(d);
  }
  return r;
}
#endif

bool read_file(const std::string& path, std::vector<std::uint8_t>* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

void usage() {
  std::fprintf(stderr,
               "usage: hybridloc-bench features [--peer opencv] [--json OUT] [--image NAME=PATH]...\n"
               "       [--repetitions N] [--upsample 0|1] [--contrast T] [--eigenspace PATH] [--data DIR]\n");
}

}  // namespace

int run_features(int argc, char** argv) {
  bool peer = false;
  std::string json_path;
  int reps = 5;
  int upsample = 1;
  float contrast = algo::SiftParams().contrast_threshold;
  std::string data_dir = HYBRIDLOC_BENCH_SHARED_DATA_DIR;
  std::string eigen_path = HYBRIDLOC_PCA_EIGENSPACE_PATH;
  std::vector<std::pair<std::string, std::string>> extra;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--peer" && has) {
      if (std::string(argv[++i]) != "opencv") {
        std::fprintf(stderr, "features: unknown peer '%s' (only opencv)\n", argv[i]);
        return 2;
      }
      peer = true;
    } else if (a == "--json" && has) {
      json_path = argv[++i];
    } else if (a == "--repetitions" && has) {
      reps = std::atoi(argv[++i]);
    } else if (a == "--upsample" && has) {
      upsample = std::atoi(argv[++i]);
    } else if (a == "--contrast" && has) {
      contrast = static_cast<float>(std::atof(argv[++i]));
    } else if (a == "--eigenspace" && has) {
      eigen_path = argv[++i];
    } else if (a == "--data" && has) {
      data_dir = argv[++i];
    } else if (a == "--image" && has) {
      const std::string v = argv[++i];
      const std::size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) {
        std::fprintf(stderr, "features: --image wants NAME=PATH, got '%s'\n", v.c_str());
        return 2;
      }
      extra.emplace_back(v.substr(0, eq), v.substr(eq + 1));
    } else {
      usage();
      return 2;
    }
  }
  if (reps < 1 || reps > 1000) {
    std::fprintf(stderr, "features: --repetitions must be 1..1000\n");
    return 2;
  }
#if !defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
  if (peer) {
    std::fprintf(stderr, "features: built without OpenCV; the peer is not available\n");
    return 2;
  }
#endif
  std::vector<Image> images = {{"graf1", data_dir + "/images/graf1.png", {}},
                               {"graf3", data_dir + "/images/graf3.png", {}},
                               {"box_in_scene", data_dir + "/images/box_in_scene.png", {}}};
  for (const auto& e : extra) images.push_back(Image{e.first, e.second, {}});
  for (Image& im : images) {
    std::string error;
    if (!sim::read_picture(im.path, &im.picture, &error)) {
      std::fprintf(stderr, "features: %s\n", error.c_str());
      return 1;
    }
  }
  Homography h13;
  {
    std::string error;
    if (!read_homography(data_dir + "/images/H1to3p.xml", &h13, &error)) {
      std::fprintf(stderr, "features: %s\n", error.c_str());
      return 1;
    }
  }
  std::vector<std::uint8_t> eigen_bytes;
  if (!read_file(eigen_path, &eigen_bytes)) {
    std::fprintf(stderr, "features: %s: cannot read the eigenspace\n", eigen_path.c_str());
    return 1;
  }
  auto eigenspace = std::make_unique<algo::PcaEigenspace>();
  if (eigenspace->load(Span<const std::uint8_t>(eigen_bytes.data(), eigen_bytes.size())) != Status::kOk) {
    std::fprintf(stderr, "features: %s: %s\n", eigen_path.c_str(),
                 algo::pca_load_error_message(eigenspace->last_error()));
    return 1;
  }
  auto buffers = std::make_unique<HostSiftBuffers>();
  algo::SiftExtractor sift(*buffers, eigenspace.get());

  struct Row {
    std::string name;
    int w, h;
    OursRun pca, s128, both;
    double cv_ms = -1;
    double pca_median_ms = 0, s128_median_ms = 0, cv_median_ms = -1;
    std::size_t cv_kp = 0;
  };
  std::vector<Row> rows;
  std::vector<Point> cv_pts[2];
#if defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
  std::vector<algo::Sift128Descriptor> cv_desc[2];
#endif
  algo::SiftParams params;
  params.upsample = upsample != 0;
  params.contrast_threshold = contrast;
  for (std::size_t i = 0; i < images.size(); ++i) {
    Row r;
    r.name = images[i].name;
    r.w = images[i].picture.width_px;
    r.h = images[i].picture.height_px;
    // Interleaved repetitions (ours PCA, ours SIFT-128, OpenCV, again...), so that a busy spell of the
    // shared machine hits all three alike; the table shows the fastest of each (least disturbed).
    std::vector<double> t_pca, t_s128, t_cv;
    for (int k = 0; k < reps; ++k) {
      params.descriptor = DescriptorKind::kPcaSift36;
      r.pca = run_ours(images[i].picture, params, sift, 1);
      params.descriptor = DescriptorKind::kSift128;
      r.s128 = run_ours(images[i].picture, params, sift, 1);
      if (!r.pca.error.empty() || !r.s128.error.empty()) {
        std::fprintf(stderr, "features: %s: extraction failed: %s\n", r.name.c_str(),
                     (r.pca.error + r.s128.error).c_str());
        return 1;
      }
      t_pca.push_back(r.pca.ms);
      t_s128.push_back(r.s128.ms);
#if defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
      if (peer) {
        CvRun c = run_opencv(images[i].picture, 1);
        t_cv.push_back(c.ms);
        r.cv_kp = c.points.size();
        if (i < 2) {
          cv_pts[i] = c.points;
          cv_desc[i] = c.desc;
        }
      }
#endif
    }
    r.pca.ms = *std::min_element(t_pca.begin(), t_pca.end());
    r.s128.ms = *std::min_element(t_s128.begin(), t_s128.end());
    r.pca_median_ms = median(t_pca);
    r.s128_median_ms = median(t_s128);
    if (!t_cv.empty()) {
      r.cv_ms = *std::min_element(t_cv.begin(), t_cv.end());
      r.cv_median_ms = median(t_cv);
    }
    rows.push_back(r);
  }
  const int pca_matches = static_cast<int>(ratio_matches(rows[0].pca.pca, rows[1].pca.pca, 0.8f).size());
  const int pca_correct = count_correct(ratio_matches(rows[0].pca.pca, rows[1].pca.pca, 0.8f),
                                        rows[0].pca.points, rows[1].pca.points, h13, 3.0);
  const auto s_m = ratio_matches(rows[0].s128.sift, rows[1].s128.sift, 0.8f);
  const int s_correct = count_correct(s_m, rows[0].s128.points, rows[1].s128.points, h13, 3.0);
  int cv_matches = -1, cv_correct = -1;
#if defined(HYBRIDLOC_HAVE_OPENCV_SIFT)
  if (peer) {
    const auto m = ratio_matches(cv_desc[0], cv_desc[1], 0.8f);
    cv_matches = static_cast<int>(m.size());
    cv_correct = count_correct(m, cv_pts[0], cv_pts[1], h13, 3.0);
  }
#endif

  std::printf(
      "hybridloc-bench features: one thread, thread CPU time, fastest of %d interleaved runs, upsample %s\n",
      reps, params.upsample ? "on" : "off");
  std::printf(
      "| image | size | ours PCA-SIFT-36 ms | ours SIFT-128 ms | ours keypoints | OpenCV ms | OpenCV "
      "keypoints | ours/OpenCV (PCA) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | %dx%d | %.1f | %.1f | %zu | %.1f | %zu | %.2f |\n", r.name.c_str(), r.w, r.h,
                r.pca.ms, r.s128.ms, r.pca.points.size(), r.cv_ms, r.cv_kp,
                r.cv_ms > 0 ? r.pca.ms / r.cv_ms : 0.0);
  }
  std::printf(
      "graf1 -> graf3 (ratio 0.8, H1to3p <= 3 px): ours PCA-SIFT-36 %d correct of %d matches; ours SIFT-128 "
      "%d "
      "of %zu; OpenCV SIFT %d of %d\n",
      pca_correct, pca_matches, s_correct, s_m.size(), cv_correct, cv_matches);
  {
    // Keypoints at the same position and scale as an earlier one (two extrema refined to one point).
    std::size_t dup = 0;
    const auto& pts = rows[0].pca.points;
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (std::fabs(pts[i].x - pts[j].x) < 1e-3f && std::fabs(pts[i].y - pts[j].y) < 1e-3f) {
          ++dup;
          break;
        }
    std::printf(
        "graf1: %zu keypoints share their position with an earlier one (several orientations or "
        "duplicates)\n",
        dup);
  }
  const algo::SiftCounters& c = rows[0].pca.counters;
  std::printf(
      "graf1 counters: extrema %u, unstable %u, low contrast %u, edge %u, border %u, found %u, capped %u, "
      "octaves %u\n",
      c.extrema, c.rejected_unstable, c.rejected_contrast, c.rejected_edge, c.rejected_border,
      c.keypoints_found, c.dropped_by_cap, c.octaves);
  std::printf(
      "footprint: host buffers SiftBuffers<2600,2240,16384> %zu bytes; camera buffers "
      "SiftBuffers<%zu,%zu,%zu> %zu "
      "bytes; PcaEigenspace %zu bytes\n",
      buffers->footprint_bytes(), algo::kCameraMaxWidthPx, algo::kCameraMaxHeightPx,
      algo::kCameraMaxKeypoints, sizeof(algo::CameraSiftBuffers), sizeof(algo::PcaEigenspace));

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    if (!out) {
      std::fprintf(stderr, "features: %s: cannot write\n", json_path.c_str());
      return 1;
    }
    out << "{\n  \"threads\": 1,\n  \"clock\": \"thread CPU time, fastest of interleaved repetitions\",\n"
        << "  \"repetitions\": " << reps << ",\n  \"upsample\": " << (params.upsample ? "true" : "false")
        << ",\n  \"images\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      out << "    {\"name\": \"" << r.name << "\", \"width_px\": " << r.w << ", \"height_px\": " << r.h
          << ", \"ours_ms\": " << r.pca.ms << ", \"ours_median_ms\": " << r.pca_median_ms
          << ", \"ours_sift128_ms\": " << r.s128.ms << ", \"ours_sift128_median_ms\": " << r.s128_median_ms
          << ", \"ours_keypoints\": " << r.pca.points.size();
      if (r.cv_ms >= 0)
        out << ", \"opencv_ms\": " << r.cv_ms << ", \"opencv_median_ms\": " << r.cv_median_ms
            << ", \"opencv_keypoints\": " << r.cv_kp;
      out << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    out << "  ],\n  \"graf1_to_graf3\": {\"ratio\": 0.8, \"max_reprojection_px\": 3,\n"
        << "    \"ours_pca_sift36\": {\"matches\": " << pca_matches
        << ", \"correct_matches\": " << pca_correct << "},\n"
        << "    \"ours_sift128\": {\"matches\": " << s_m.size() << ", \"correct_matches\": " << s_correct
        << "}";
    if (cv_matches >= 0)
      out << ",\n    \"opencv_sift\": {\"matches\": " << cv_matches << ", \"correct_matches\": " << cv_correct
          << "}";
    out << "\n  },\n  \"footprint_bytes\": {\"host_buffers\": " << buffers->footprint_bytes()
        << ", \"camera_buffers\": " << sizeof(algo::CameraSiftBuffers)
        << ", \"pca_eigenspace\": " << sizeof(algo::PcaEigenspace) << "}\n}\n";
  }
  return 0;
}

}  // namespace hybridloc::bench
