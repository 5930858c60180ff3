// hybridloc-vision commands (vision.h): argument checks, picture loading, feature extraction
// (feature_extractor.h), matching (matching.h), homographies (homography.h), stereo depth (algo
// StereoDepth) and the JSON result files (json_writer.h).
#include "vision.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "cli_args.h"
#include "disparity_eval.h"
#include "feature_extractor.h"
#include "homography.h"
#include "hybridloc/algo/stereo_depth.h"
#include "json_writer.h"
#include "matching.h"
#include "opencv_xml.h"

namespace hybridloc::vision {
namespace {

constexpr const char* kUsage =
    "usage: hybridloc-vision match A B [--homography H.xml] [--ratio R] --json OUT\n"
    "       hybridloc-vision find --object OBJ --scene SCENE [--ratio R] [--threshold PX] [--seed N] --json "
    "OUT\n"
    "       hybridloc-vision stereo --left L --right R [--gt GT.png] [--max-disparity PX] [--window-radius "
    "PX]\n"
    "                               [--min-zncc Z] [--uniqueness U] [--focal-px F --baseline-mm B] --json "
    "OUT\n"
    "  common: [--descriptor sift|pca-sift] [--no-upsample] [--eigenspace FILE]\n"
    "       hybridloc-vision --help | -h | --version\n";

// What a command needs to report an error.
struct Io {
  std::ostream& out;
  std::ostream& err;
};

int usage_error(const Io& io, const std::string& why) {
  io.err << "hybridloc-vision: " << why << "\n" << kUsage;
  return kExitUsage;
}
int failure(const Io& io, const std::string& why) {
  io.err << "hybridloc-vision: " << why << "\n";
  return kExitFailure;
}

bool write_text(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    *error = path + ": cannot be opened for writing";
    return false;
  }
  f << text;
  f.flush();
  if (!f) {
    *error = path + ": write failed";
    return false;
  }
  return true;
}

// Options every command accepts, and how they set up extraction.
const std::set<std::string> kCommonValues = {"json", "descriptor", "eigenspace"};
const std::set<std::string> kCommonFlags = {"no-upsample"};

std::set<std::string> with_common(std::set<std::string> s, const std::set<std::string>& common) {
  s.insert(common.begin(), common.end());
  return s;
}

bool extract_options(const ParsedArgs& a, ExtractOptions* o, std::string* error) {
  if (a.has("descriptor") && !parse_descriptor(a.get("descriptor"), &o->descriptor)) {
    *error = "--descriptor must be pca-sift or sift, not '" + a.get("descriptor") + "'";
    return false;
  }
  o->upsample = a.flags.count("no-upsample") == 0;  // Lowe doubles the image first
  o->eigenspace_path = a.get("eigenspace");
  return true;
}

bool load(const std::string& path, sim::Picture* p, std::string* error) {
  return sim::read_picture(path, p, error);
}

// ---- match ----
int cmd_match(const std::vector<std::string>& args, const Io& io) {
  ParsedArgs a;
  std::string error;
  if (!parse_args(args, with_common({"homography", "ratio"}, kCommonValues), kCommonFlags, &a, &error)) {
    return usage_error(io, error);
  }
  if (a.positional.size() != 2) return usage_error(io, "match needs two pictures A B");
  if (!a.has("json")) return usage_error(io, "match needs --json OUT");
  double ratio = 0.8;
  if (a.has("ratio") && !parse_number("ratio", a.get("ratio"), 0.01, 1.0, &ratio, &error)) {
    return usage_error(io, error);
  }
  ExtractOptions eo;
  if (!extract_options(a, &eo, &error)) return usage_error(io, error);
  Matrix3 h{};
  const bool with_h = a.has("homography");
  if (with_h && !read_opencv_matrix3(a.get("homography"), "", &h, &error)) return failure(io, error);

  sim::Picture pa, pb;
  if (!load(a.positional[0], &pa, &error) || !load(a.positional[1], &pb, &error)) return failure(io, error);
  FeatureExtractor fx;
  ImageFeatures fa, fb;
  if (!fx.extract(pa, eo, &fa, &error)) return failure(io, a.positional[0] + ": " + error);
  if (!fx.extract(pb, eo, &fb, &error)) return failure(io, a.positional[1] + ": " + error);
  const std::vector<Match> matches = ratio_matches(fa.descriptors, fb.descriptors, fa.dim, ratio);
  int correct = 0;
  std::vector<bool> is_correct(matches.size(), false);
  if (with_h) {
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const algo::Keypoint& ka = fa.keypoints[static_cast<std::size_t>(matches[i].a)];
      const algo::Keypoint& kb = fb.keypoints[static_cast<std::size_t>(matches[i].b)];
      Point2d q;
      if (apply_homography(h, Point2d{ka.x_px, ka.y_px}, &q) &&
          std::hypot(q.x - kb.x_px, q.y - kb.y_px) <= 3.0) {
        is_correct[i] = true;
        ++correct;
      }
    }
  }
  std::ostringstream js;
  JsonWriter j(js);
  j.begin_object();
  j.key("command").value("match");
  j.key("a").value(a.positional[0]);
  j.key("b").value(a.positional[1]);
  j.key("descriptor").value(descriptor_name(eo.descriptor));
  j.key("upsample").value(eo.upsample);
  j.key("ratio").value(ratio);
  j.key("keypoints").begin_array().value(fa.keypoints.size()).value(fb.keypoints.size()).end_array();
  j.key("keypoints_dropped").begin_array().value(fa.dropped_by_cap).value(fb.dropped_by_cap).end_array();
  j.key("extraction_ms").begin_array().value(fa.extraction_ms).value(fb.extraction_ms).end_array();
  j.key("matches").value(matches.size());
  if (with_h) {
    j.key("homography").value(a.get("homography"));
    j.key("correct_threshold_px").value(3.0);
    j.key("correct_matches").value(correct);
  }
  j.key("match_list").begin_array();
  for (std::size_t i = 0; i < matches.size(); ++i) {
    const algo::Keypoint& ka = fa.keypoints[static_cast<std::size_t>(matches[i].a)];
    const algo::Keypoint& kb = fb.keypoints[static_cast<std::size_t>(matches[i].b)];
    j.begin_array().value(static_cast<double>(ka.x_px)).value(static_cast<double>(ka.y_px));
    j.value(static_cast<double>(kb.x_px)).value(static_cast<double>(kb.y_px));
    j.value(static_cast<double>(matches[i].distance));
    if (with_h) j.value(static_cast<bool>(is_correct[i]));
    j.end_array();
  }
  j.end_array();
  j.end_object();
  if (!write_text(a.get("json"), js.str(), &error)) return failure(io, error);
  io.out << "match: keypoints " << fa.keypoints.size() << " / " << fb.keypoints.size() << ", matches "
         << matches.size();
  if (with_h) io.out << ", correct " << correct;
  io.out << ", extraction " << fa.extraction_ms << " / " << fb.extraction_ms << " ms\n";
  return kExitOk;
}

// ---- find ----
int cmd_find(const std::vector<std::string>& args, const Io& io) {
  ParsedArgs a;
  std::string error;
  if (!parse_args(args, with_common({"object", "scene", "ratio", "threshold", "seed"}, kCommonValues),
                  kCommonFlags, &a, &error)) {
    return usage_error(io, error);
  }
  if (!a.positional.empty())
    return usage_error(io, "find takes no positional argument: '" + a.positional[0] + "'");
  if (!a.has("object") || !a.has("scene"))
    return usage_error(io, "find needs --object OBJ and --scene SCENE");
  if (!a.has("json")) return usage_error(io, "find needs --json OUT");
  double ratio = 0.75, threshold = 3.0, seed = 1.0;
  if (a.has("ratio") && !parse_number("ratio", a.get("ratio"), 0.01, 1.0, &ratio, &error))
    return usage_error(io, error);
  if (a.has("threshold") && !parse_number("threshold", a.get("threshold"), 0.1, 100.0, &threshold, &error)) {
    return usage_error(io, error);
  }
  if (a.has("seed") && !parse_number("seed", a.get("seed"), 0.0, 4294967295.0, &seed, &error)) {
    return usage_error(io, error);
  }
  ExtractOptions eo;
  if (!extract_options(a, &eo, &error)) return usage_error(io, error);
  sim::Picture po, ps;
  if (!load(a.get("object"), &po, &error) || !load(a.get("scene"), &ps, &error)) return failure(io, error);
  FeatureExtractor fx;
  ImageFeatures fo, fs;
  if (!fx.extract(po, eo, &fo, &error)) return failure(io, a.get("object") + ": " + error);
  if (!fx.extract(ps, eo, &fs, &error)) return failure(io, a.get("scene") + ": " + error);
  const std::vector<Match> matches = ratio_matches(fo.descriptors, fs.descriptors, fo.dim, ratio);
  std::vector<Point2d> src, dst;
  for (const Match& m : matches) {
    const algo::Keypoint& ko = fo.keypoints[static_cast<std::size_t>(m.a)];
    const algo::Keypoint& ks = fs.keypoints[static_cast<std::size_t>(m.b)];
    src.push_back(Point2d{ko.x_px, ko.y_px});
    dst.push_back(Point2d{ks.x_px, ks.y_px});
  }
  RansacParams rp;
  rp.threshold_px = threshold;
  rp.seed = static_cast<std::uint64_t>(seed);
  const RansacResult r = ransac_homography(src, dst, rp);
  const double w = po.width_px, hgt = po.height_px;
  const Point2d corners_in[4] = {{0.0, 0.0}, {w, 0.0}, {w, hgt}, {0.0, hgt}};
  Point2d corners[4];
  bool corners_ok = r.found;
  for (int k = 0; k < 4 && corners_ok; ++k) corners_ok = apply_homography(r.h, corners_in[k], &corners[k]);

  std::ostringstream js;
  JsonWriter j(js);
  j.begin_object();
  j.key("command").value("find");
  j.key("object").value(a.get("object"));
  j.key("scene").value(a.get("scene"));
  j.key("descriptor").value(descriptor_name(eo.descriptor));
  j.key("upsample").value(eo.upsample);
  j.key("ratio").value(ratio);
  j.key("threshold_px").value(threshold);
  j.key("keypoints").begin_array().value(fo.keypoints.size()).value(fs.keypoints.size()).end_array();
  j.key("keypoints_dropped").begin_array().value(fo.dropped_by_cap).value(fs.dropped_by_cap).end_array();
  j.key("extraction_ms").begin_array().value(fo.extraction_ms).value(fs.extraction_ms).end_array();
  j.key("matches").value(matches.size());
  j.key("found").value(corners_ok);
  j.key("inliers").value(r.found ? r.inliers : 0);
  j.key("iterations").value(r.iterations);
  if (corners_ok) {
    j.key("homography").begin_array();
    for (double v : r.h) j.value(v);
    j.end_array();
    j.key("corners").begin_array();
    for (const Point2d& c : corners) j.begin_array().value(c.x).value(c.y).end_array();
    j.end_array();
  } else {
    j.key("homography").null();
    j.key("corners").null();
  }
  j.end_object();
  if (!write_text(a.get("json"), js.str(), &error)) return failure(io, error);
  if (!corners_ok) {
    return failure(io, "no homography found between " + a.get("object") + " and " + a.get("scene") + " (" +
                           std::to_string(matches.size()) + " ratio-test matches)");
  }
  io.out << "find: matches " << matches.size() << ", inliers " << r.inliers << ", corners";
  for (const Point2d& c : corners) io.out << " (" << c.x << ", " << c.y << ")";
  io.out << "\n";
  return kExitOk;
}

// ---- stereo ----
int cmd_stereo(const std::vector<std::string>& args, const Io& io) {
  ParsedArgs a;
  std::string error;
  const std::set<std::string> values = {"left",          "right",      "gt",         "max-disparity",
                                        "window-radius", "min-zncc",   "uniqueness", "min-texture",
                                        "focal-px",      "baseline-mm"};
  if (!parse_args(args, with_common(values, kCommonValues), kCommonFlags, &a, &error))
    return usage_error(io, error);
  if (!a.positional.empty())
    return usage_error(io, "stereo takes no positional argument: '" + a.positional[0] + "'");
  if (!a.has("left") || !a.has("right")) return usage_error(io, "stereo needs --left L and --right R");
  if (!a.has("json")) return usage_error(io, "stereo needs --json OUT");
  algo::StereoConfig sc;
  double v = 0.0;
  if (a.has("max-disparity")) {
    if (!parse_number("max-disparity", a.get("max-disparity"), 2.0, algo::kStereoMaxDisparityPx, &v,
                      &error)) {
      return usage_error(io, error);
    }
    sc.max_disparity_px = static_cast<std::int32_t>(v);
  }
  if (a.has("window-radius")) {
    if (!parse_number("window-radius", a.get("window-radius"), 1.0, algo::kStereoMaxWindowRadiusPx, &v,
                      &error)) {
      return usage_error(io, error);
    }
    sc.window_radius_px = static_cast<std::int32_t>(v);
  }
  if (a.has("min-zncc")) {
    if (!parse_number("min-zncc", a.get("min-zncc"), -1.0, 1.0, &v, &error)) return usage_error(io, error);
    sc.min_zncc = static_cast<float>(v);
  }
  if (a.has("uniqueness")) {
    if (!parse_number("uniqueness", a.get("uniqueness"), 0.01, 1.0, &v, &error))
      return usage_error(io, error);
    sc.uniqueness_ratio = static_cast<float>(v);
  }
  if (a.has("min-texture")) {
    if (!parse_number("min-texture", a.get("min-texture"), 0.0, 255.0, &v, &error))
      return usage_error(io, error);
    sc.min_texture_stddev = static_cast<float>(v);
  }
  if (sc.check() != Status::kOk)
    return usage_error(io, "the stereo options do not form a valid configuration");
  const bool with_3d = a.has("focal-px") || a.has("baseline-mm");
  algo::StereoCalibration calib;
  if (with_3d) {
    if (!a.has("focal-px") || !a.has("baseline-mm"))
      return usage_error(io, "3D points need --focal-px and --baseline-mm");
    if (!parse_number("focal-px", a.get("focal-px"), 1e-3, 1e7, &calib.focal_px, &error) ||
        !parse_number("baseline-mm", a.get("baseline-mm"), 1e-3, 1e7, &calib.baseline_mm, &error)) {
      return usage_error(io, error);
    }
  }
  ExtractOptions eo;
  if (!extract_options(a, &eo, &error)) return usage_error(io, error);
  eo.descriptors = false;  // keypoint positions are all stereo needs

  sim::Picture pl, pr, pg;
  if (!load(a.get("left"), &pl, &error) || !load(a.get("right"), &pr, &error)) return failure(io, error);
  if (pl.width_px != pr.width_px || pl.height_px != pr.height_px) {
    return failure(io, "a rectified stereo pair has equal sizes, but " + a.get("left") + " is " +
                           std::to_string(pl.width_px) + " x " + std::to_string(pl.height_px) + " px and " +
                           a.get("right") + " is " + std::to_string(pr.width_px) + " x " +
                           std::to_string(pr.height_px) + " px");
  }
  const bool with_gt = a.has("gt");
  if (with_gt) {
    if (!load(a.get("gt"), &pg, &error)) return failure(io, error);
    if (pg.width_px != pl.width_px || pg.height_px != pl.height_px) {
      return failure(io, a.get("gt") + ": ground truth is " + std::to_string(pg.width_px) + " x " +
                             std::to_string(pg.height_px) + " px, the left image " +
                             std::to_string(pl.width_px) + " x " + std::to_string(pl.height_px) + " px");
    }
  }
  if (static_cast<std::uint32_t>(pl.width_px) > algo::kStereoMaxImageSidePx ||
      static_cast<std::uint32_t>(pl.height_px) > algo::kStereoMaxImageSidePx) {
    return failure(
        io, "stereo images are limited to " + std::to_string(algo::kStereoMaxImageSidePx) + " px a side");
  }
  if (with_3d) {
    calib.cx_px = 0.5 * (pl.width_px - 1);
    calib.cy_px = 0.5 * (pl.height_px - 1);
  }
  FeatureExtractor fx;
  ImageFeatures fl;
  if (!fx.extract(pl, eo, &fl, &error)) return failure(io, a.get("left") + ": " + error);
  // SIFT repeats a position once per dominant orientation: one stereo sample per position.
  std::vector<algo::ImagePoint> points;
  {
    std::set<std::pair<float, float>> seen;
    for (const algo::Keypoint& k : fl.keypoints) {
      if (seen.insert({k.x_px, k.y_px}).second) points.push_back(algo::ImagePoint{k.x_px, k.y_px});
    }
  }
  std::vector<algo::StereoMatch> res(points.size());
  GrayImageRef left(pl.gray.data(), pl.gray.size()), right(pr.gray.data(), pr.gray.size());
  if (left.set_size(static_cast<std::uint32_t>(pl.width_px), static_cast<std::uint32_t>(pl.height_px)) !=
          Status::kOk ||
      right.set_size(static_cast<std::uint32_t>(pr.width_px), static_cast<std::uint32_t>(pr.height_px)) !=
          Status::kOk) {
    return failure(io, "the stereo pictures do not fit their buffers");
  }
  auto sd = std::make_unique<algo::StereoDepth>(sc);
  const auto t0 = std::chrono::steady_clock::now();
  // One call takes at most kStereoMaxKeypoints: more positions go in several calls (counters add up).
  Status s = Status::kOk;
  for (std::size_t first = 0; first < points.size() && s == Status::kOk; first += algo::kStereoMaxKeypoints) {
    const std::size_t n = std::min(algo::kStereoMaxKeypoints, points.size() - first);
    const Span<const algo::ImagePoint> pts(points.data() + first, n);
    const Span<algo::StereoMatch> out(res.data() + first, n);
    s = with_3d ? sd->compute(left, right, pts, calib, algo::CameraMount{}, algo::CaptureAngles{}, out)
                : sd->match(left, right, pts, out);
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (s != Status::kOk)
    return failure(io, std::string("stereo depth refused the pair: ") + status_message(s) + " (" +
                           sd->last_refusal() + ")");
  const double stereo_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();

  std::vector<DisparitySample> samples;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (res[i].valid) samples.push_back(DisparitySample{points[i].x_px, points[i].y_px, res[i].disparity_px});
  }
  DisparityScore score;
  if (with_gt && !score_disparities(samples, pg, pl.width_px, pl.height_px, 1.0, &score, &error)) {
    return failure(io, error);
  }
  const algo::StereoCounters& c = sd->counters();
  std::ostringstream js;
  JsonWriter j(js);
  j.begin_object();
  j.key("command").value("stereo");
  j.key("left").value(a.get("left"));
  j.key("right").value(a.get("right"));
  j.key("size_px").begin_array().value(pl.width_px).value(pl.height_px).end_array();
  j.key("upsample").value(eo.upsample);
  j.key("keypoints").value(fl.keypoints.size());
  j.key("keypoints_dropped").value(fl.dropped_by_cap);
  j.key("positions").value(points.size());
  j.key("matched").value(samples.size());
  j.key("rejected").begin_object();
  j.key("out_of_image").value(static_cast<int>(c.out_of_image));
  j.key("low_texture").value(static_cast<int>(c.low_texture));
  j.key("low_correlation").value(static_cast<int>(c.low_correlation));
  j.key("ambiguous").value(static_cast<int>(c.ambiguous));
  j.key("left_right_inconsistent").value(static_cast<int>(c.left_right_inconsistent));
  j.key("out_of_range").value(static_cast<int>(c.out_of_range));
  j.end_object();
  j.key("config").begin_object();
  j.key("min_disparity_px").value(sc.min_disparity_px);
  j.key("max_disparity_px").value(sc.max_disparity_px);
  j.key("window_radius_px").value(sc.window_radius_px);
  j.key("min_texture_stddev").value(static_cast<double>(sc.min_texture_stddev));
  j.key("min_zncc").value(static_cast<double>(sc.min_zncc));
  j.key("uniqueness_ratio").value(static_cast<double>(sc.uniqueness_ratio));
  j.key("left_right_tolerance_px").value(sc.left_right_tolerance_px);
  j.end_object();
  j.key("extraction_ms").value(fl.extraction_ms);
  j.key("stereo_ms").value(stereo_ms);
  if (with_gt) {
    j.key("gt").value(a.get("gt"));
    j.key("gt_known").value(score.known);
    j.key("within_1px").value(score.within);
    j.key("within_1px_rate").value(score.within_rate);
    j.key("mean_abs_error_px").value(score.mean_abs_error_px);
  }
  // [x_px, y_px, disparity_px] per matched keypoint; with a calibration also its point in the
  // robot frame of a head at height 0 with pan = tilt = 0 (x forward, y left, z up): [x_mm, y_mm, z_mm].
  j.key("points").begin_array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!res[i].valid) continue;
    j.begin_array().value(static_cast<double>(points[i].x_px)).value(static_cast<double>(points[i].y_px));
    j.value(static_cast<double>(res[i].disparity_px));
    if (with_3d) {
      j.value(static_cast<double>(res[i].robot_mm.x_mm)).value(static_cast<double>(res[i].robot_mm.y_mm));
      j.value(static_cast<double>(res[i].robot_mm.z_mm));
    }
    j.end_array();
  }
  j.end_array();
  j.end_object();
  if (!write_text(a.get("json"), js.str(), &error)) return failure(io, error);
  io.out << "stereo: keypoints " << fl.keypoints.size() << " (" << points.size() << " positions), matched "
         << samples.size();
  if (with_gt)
    io.out << ", within 1 px " << score.within << " of " << score.known << " = " << score.within_rate;
  io.out << ", extraction " << fl.extraction_ms << " ms, stereo " << stereo_ms << " ms\n";
  return kExitOk;
}

}  // namespace

int run_vision(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Io io{out, err};
  if (args.empty()) return usage_error(io, "no command");
  const std::string& cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  // --help or -h anywhere (`hybridloc-vision match --help` too): the usage on stdout. (--version: main.cpp.)
  bool help = cmd == "help";
  for (const std::string& a : args) help = help || a == "--help" || a == "-h";
  if (help) {
    out << kUsage;
    return kExitOk;
  }
  if (cmd == "match") return cmd_match(rest, io);
  if (cmd == "find") return cmd_find(rest, io);
  if (cmd == "stereo") return cmd_stereo(rest, io);
  return usage_error(io, "unknown command '" + cmd + "'");
}

}  // namespace hybridloc::vision
