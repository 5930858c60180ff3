// read_mcap_info / read_mcap_recording / read_mcap_view_image (mcap_recording.h): one pass over the
// file with hal::McapReader, decoding with the hal CDR decoders, then the Recording assembled from what
// the node marks confirm.
#include "hybridloc/mapping/mcap_recording.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/hal/file_byte_source.h"
#include "hybridloc/hal/mcap_reader.h"
#include "hybridloc/hal/ros2_cdr_reader.h"
#include "mcap_image_features.h"
#include "mcap_recording_parse.h"

namespace hybridloc::mapping {
namespace {

constexpr double kThinDistanceMm = 50.0;
constexpr double kThinTurnDeg = 2.0;

// The odometry pose at `stamp`: interpolated between the poses around it (theta the short way); before
// the first or after the last: the nearest.
algo::Pose2 odometry_at(const std::vector<detail::McapOdomPose>& odom, std::uint64_t stamp_ns) {
  auto it = std::lower_bound(odom.begin(), odom.end(), stamp_ns,
                             [](const detail::McapOdomPose& p, std::uint64_t s) { return p.stamp_ns < s; });
  if (it == odom.end()) return odom.back().pose;
  if (it->stamp_ns == stamp_ns || it == odom.begin()) return it->pose;
  const detail::McapOdomPose& b = *it;
  const detail::McapOdomPose& a = *(it - 1);
  const double t = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  algo::Pose2 p;
  p.x_mm = a.pose.x_mm + t * (b.pose.x_mm - a.pose.x_mm);
  p.y_mm = a.pose.y_mm + t * (b.pose.y_mm - a.pose.y_mm);
  p.theta_rad =
      algo::wrap_angle_rad(a.pose.theta_rad + t * algo::wrap_angle_rad(b.pose.theta_rad - a.pose.theta_rad));
  return p;
}

bool close_by_odometry(const algo::Pose2& a, const algo::Pose2& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm) < kThinDistanceMm &&
         std::fabs(algo::wrap_angle_rad(a.theta_rad - b.theta_rad)) < algo::deg_to_rad(kThinTurnDeg);
}

std::string file_stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

// The recording's scans (odometry, thinning) into out->scans; scan_index[i]: the index in out->scans
// of parsed scan i (or SIZE_MAX when thinned).
void assemble_scans(const detail::McapParsed& parsed, const McapReadOptions& options, Recording* out,
                    std::vector<std::size_t>* scan_index) {
  const bool odometry = options.odometry && !parsed.odom.empty();
  scan_index->assign(parsed.scans.size(), static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < parsed.scans.size(); ++i) {
    const detail::McapScan& s = parsed.scans[i];
    RecordedScan scan;
    scan.has_odometry = odometry;
    if (odometry) scan.odometry = odometry_at(parsed.odom, s.stamp_ns);
    const bool keep = s.marked || out->scans.empty() || !options.thin || !odometry ||
                      !close_by_odometry(out->scans.back().odometry, scan.odometry);
    if (!keep) continue;
    scan.points_mm = s.points_mm;
    (*scan_index)[i] = out->scans.size();
    out->scans.push_back(std::move(scan));
  }
}

bool load_image(const std::string& path, const detail::McapImageRef& ref, int* width, int* height,
                std::vector<std::uint8_t>* pixels, std::string* error) {
  if (!ref.cdr.empty()) return detail::decode_mono8_image(path, ref.cdr, width, height, pixels, error);
  return detail::read_mono8_image(path, ref.offset, ref.size, width, height, pixels, error);
}

// A bag without ViewFeatures: each sweep's image pairs become its views, with features computed from
// them (mcap_image_features.h).
bool compute_image_views(const std::string& path, const McapReadOptions& options, detail::McapParsed* parsed,
                         std::string* error) {
  bool any = false;
  for (const detail::McapSweep& s : parsed->sweeps) any = any || !s.image_views.empty();
  if (!any) return true;
  detail::ImageFeatures extractor;
  if (!extractor.init(options.eigenspace_path, error)) return false;
  std::size_t views = 0;
  for (detail::McapSweep& sweep : parsed->sweeps) {
    const double directions = static_cast<double>(sweep.image_views.size());
    for (std::size_t k = 0; k < sweep.image_views.size(); ++k) {
      const detail::McapImageView& iv = sweep.image_views[k];
      detail::StereoPairView pair;
      int rw = 0, rh = 0;
      if (!load_image(path, iv.left, &pair.width, &pair.height, &pair.left, error) ||
          !load_image(path, iv.right, &rw, &rh, &pair.right, error)) {
        return false;
      }
      if (rw != pair.width || rh != pair.height) {
        *error = path + ": node \"" + sweep.node + "\": a view's left and right images differ in size";
        return false;
      }
      pair.calib.focal_px = iv.focal_px;
      pair.calib.focal_y_px = iv.focal_y_px;
      pair.calib.cx_px = iv.cx_px;
      pair.calib.cy_px = iv.cy_px;
      pair.calib.baseline_mm = iv.baseline_mm;
      if (pair.calib.check() != Status::kOk) {
        *error = path + ": node \"" + sweep.node + "\": a view without a usable calibration (" +
                 options.topics.left_info + " K, " + options.topics.right_info + " P)";
        return false;
      }
      pair.angles.pan_rad = iv.pan_rad;
      pair.angles.tilt_rad = iv.tilt_rad;
      detail::McapView view;
      view.view = static_cast<std::uint32_t>(k);
      view.pan_rad = iv.pan_rad;
      view.tilt_rad = iv.tilt_rad;
      view.left_image_offset = iv.left.offset;
      view.left_image_size = iv.left.size;
      view.left_image_cdr = iv.left.cdr;
      const double sector_px = iv.focal_px * std::tan(algo::kPi / std::max(1.0, directions));
      std::string why;
      if (!extractor.compute(pair, options.camera_mount, sector_px, &view.features, &why)) {
        *error = path + ": node \"" + sweep.node + "\": " + why;
        return false;
      }
      sweep.views.push_back(std::move(view));
      ++views;
    }
  }
  parsed->info.views = views;
  return true;
}

}  // namespace

bool read_mcap_info(const std::string& path, McapRecordingInfo* info, std::string* error) {
  detail::McapParsed parsed;
  McapReadOptions options;
  if (!detail::parse_mcap(path, options, false, &parsed, error)) return false;
  *info = parsed.info;
  return true;
}

bool read_mcap_recording(const std::string& path, const McapReadOptions& options, Recording* out,
                         McapRecordingInfo* info, std::string* error) {
  detail::McapParsed parsed;
  if (!detail::parse_mcap(path, options, true, &parsed, error)) return false;
  if (parsed.feature_messages == 0 && !options.eigenspace_path.empty() &&
      !compute_image_views(path, options, &parsed, error)) {
    return false;
  }
  if (parsed.scan_channels == 0) {
    if (error != nullptr)
      *error = path + ": no " + options.topics.scan + " topic (sensor_msgs/msg/LaserScan)";
    return false;
  }
  Recording rec;
  rec.source = file_stem(path);
  std::vector<std::size_t> scan_index;
  assemble_scans(parsed, options, &rec, &scan_index);
  std::map<std::string, std::size_t> node_of;
  for (const detail::McapSweep& sweep : parsed.sweeps) {
    const std::size_t scan = scan_index[sweep.scan];
    auto found = node_of.find(sweep.node);
    if (found == node_of.end()) {
      RecordedNode node;
      node.name = sweep.node;
      node.scan = scan;
      found = node_of.emplace(sweep.node, rec.nodes.size()).first;
      rec.nodes.push_back(std::move(node));
    }
    RecordedNode& node = rec.nodes[found->second];
    const bool at_node_point = scan == node.scan;
    for (const detail::McapView& v : sweep.views) {
      RecordedView view;
      view.pan_rad = v.pan_rad;
      view.tilt_rad = v.tilt_rad;
      view.scan = at_node_point ? RecordedView::kAtNodePoint : scan;
      view.station = sweep.station;
      const std::size_t index = node.views.size();
      node.views.push_back(view);
      for (RecordedFeature f : v.features) {
        f.view = index;
        node.features.push_back(std::move(f));
      }
    }
  }
  *out = std::move(rec);
  if (info != nullptr) *info = parsed.info;
  return true;
}

bool read_mcap_view_image(const std::string& path, const std::string& node, std::size_t view, int* width,
                          int* height, std::vector<std::uint8_t>* pixels, std::string* error) {
  return read_mcap_view_image(path, McapTopicNames(), node, view, width, height, pixels, error);
}

bool read_mcap_view_image(const std::string& path, const McapTopicNames& topics, const std::string& node,
                          std::size_t view, int* width, int* height, std::vector<std::uint8_t>* pixels,
                          std::string* error) {
  detail::McapParsed parsed;
  McapReadOptions options;
  options.topics = topics;
  if (!detail::parse_mcap(path, options, false, &parsed, error, true)) return false;
  const detail::McapView* found = nullptr;
  std::size_t index = 0, views = 0;
  bool known = false;
  for (const detail::McapSweep& sweep : parsed.sweeps) {
    if (sweep.node != node) continue;
    known = true;
    for (const detail::McapView& v : sweep.views) {
      if (index++ == view) found = &v;
      ++views;
    }
  }
  if (found == nullptr) {
    if (error != nullptr) {
      *error = !known ? path + ": node \"" + node + "\" is not in the recording"
                      : path + ": node \"" + node + "\": view " + std::to_string(view) + " out of range (" +
                            std::to_string(views) + " views)";
    }
    return false;
  }
  if (found->left_image_size == 0) {
    if (error != nullptr) {
      *error = path + ": node \"" + node + "\": view " + std::to_string(view) + " has no image (" +
               topics.left_image + ")";
    }
    return false;
  }
  if (!found->left_image_cdr.empty()) {
    return detail::decode_mono8_image(path, found->left_image_cdr, width, height, pixels, error);
  }
  return detail::read_mono8_image(path, found->left_image_offset, found->left_image_size, width, height,
                                  pixels, error);
}

}  // namespace hybridloc::mapping
