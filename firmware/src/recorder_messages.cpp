// Recorder (recorder.h): the contents of each message of docs/recording-format.md, encoded with
// hal/ros2_cdr.h into the caller's buffer and written by Recorder::write (recorder.cpp).
#include <cmath>
#include <cstring>

#include "hybridloc/firmware/recorder.h"

namespace hybridloc::firmware {
namespace {

hal::Ros2Header header_at(std::uint64_t stamp_us, const char* frame) {
  hal::Ros2Header h;
  h.stamp.sec = static_cast<std::int32_t>(stamp_us / 1000000u);
  h.stamp.nanosec = static_cast<std::uint32_t>((stamp_us % 1000000u) * 1000u);
  h.frame_id = frame;
  return h;
}

// The left-image pixel of a point of the robot frame (the inverse of algo::camera_to_robot_mm);
// false behind the camera.
bool project_mm(const algo::Point3& p, const algo::StereoCalibration& g, const algo::CameraMount& mount,
                double pan_rad, double tilt_rad, float* u_px, float* v_px) {
  const double dx = static_cast<double>(p.x_mm) - mount.pivot_x_mm;
  const double dy = static_cast<double>(p.y_mm) - mount.pivot_y_mm;
  const double cp = std::cos(pan_rad), sp = std::sin(pan_rad);
  const double fwd_t = cp * dx + sp * dy;
  const double left = -sp * dx + cp * dy;
  const double up_t = static_cast<double>(p.z_mm) - mount.height_mm;
  const double ct = std::cos(tilt_rad), st = std::sin(tilt_rad);
  const double fwd = ct * fwd_t + st * up_t - mount.eye_forward_mm;
  const double up = -st * fwd_t + ct * up_t - mount.eye_up_mm;
  const double x_c = -(left - mount.eye_left_mm);
  const double y_c = -up;
  if (!(fwd > 1e-6) || g.focal_px <= 0.0) return false;
  *u_px = static_cast<float>(g.focal_px * x_c / fwd + g.cx_px);
  *v_px = static_cast<float>(g.fy_px() * y_c / fwd + g.cy_px);
  return true;
}

}  // namespace

Status Recorder::scan(const hal::MergedScan& scan, std::uint64_t stamp_us, const hal::OdometryPose* pose) {
  if (pose != nullptr) {
    hal::Ros2Odometry o;
    o.header = header_at(stamp_us, "odom");
    o.child_frame_id = "base_link";
    o.position_m[0] = pose->x_mm / 1000.0;
    o.position_m[1] = pose->y_mm / 1000.0;
    o.orientation_xyzw[2] = std::sin(pose->theta_rad / 2.0);
    o.orientation_xyzw[3] = std::cos(pose->theta_rad / 2.0);
    o.pose_covariance[0] = -1.0;  // the sources give no covariance
    o.twist_covariance[0] = -1.0;
    HL_TRY(write(RecordTopic::kOdom, stamp_us, hal::encode_odometry(o, buffer())));
  }
  HL_TRY(hal::scan_points_to_ranges(Span<const hal::MergedPoint>(scan.points.data(), scan.points.size()),
                                    Span<float>(ranges_m_, hal::kScanBins)));
  hal::Ros2LaserScan m;
  m.header = header_at(stamp_us, "base_link");
  m.angle_min_rad = static_cast<float>(hal::kScanAngleMinRad);
  m.angle_increment_rad = static_cast<float>(hal::kScanAngleIncrementRad);
  m.angle_max_rad =
      static_cast<float>(hal::kScanAngleMinRad + (hal::kScanBins - 1) * hal::kScanAngleIncrementRad);
  m.range_min_m = 0.0f;
  m.range_max_m = static_cast<float>(hal::ScanMergerConfig().max_range_mm) / 1000.0f;
  m.ranges_m = Span<const float>(ranges_m_, hal::kScanBins);
  return write(RecordTopic::kScan, stamp_us, hal::encode_laser_scan(m, buffer()));
}

Status Recorder::joints(std::uint64_t stamp_us, double pan_rad, double tilt_rad) {
  static const char* const kNames[2] = {"pan", "tilt"};
  const double position[2] = {pan_rad, tilt_rad};
  hal::Ros2JointState j;
  j.header = header_at(stamp_us, "base_link");
  j.names = Span<const char* const>(kNames, 2);
  j.position = Span<const double>(position, 2);
  return write(RecordTopic::kJoints, stamp_us, hal::encode_joint_state(j, buffer()));
}

Status Recorder::image_pair(std::uint64_t stamp_us, const RecordImages& pair) {
  const GrayImageRef* eyes[2] = {pair.left, pair.right};
  const char* frames[2] = {"stereo_left_optical", "stereo_right_optical"};
  const RecordTopic topics[2] = {RecordTopic::kLeftImage, RecordTopic::kRightImage};
  for (int e = 0; e < 2; ++e) {
    if (eyes[e] == nullptr) return Status::kInvalidArgument;
    hal::Ros2Image m;
    m.header = header_at(stamp_us, frames[e]);
    m.width = eyes[e]->width_px();
    m.height = eyes[e]->height_px();
    m.encoding = "mono8";
    m.step = m.width;
    m.data = Span<const std::uint8_t>(eyes[e]->data(), eyes[e]->size_px());
    HL_TRY(write(topics[e], stamp_us, hal::encode_image(m, buffer())));
  }
  const std::uint32_t w = pair.left->width_px(), h = pair.left->height_px();
  HL_TRY(camera_info(RecordTopic::kLeftInfo, stamp_us, frames[0], w, h, pair.geometry, 0.0));
  const double tx_m = -pair.geometry.focal_px * pair.geometry.baseline_mm / 1000.0;
  return camera_info(RecordTopic::kRightInfo, stamp_us, frames[1], w, h, pair.geometry, tx_m);
}

Status Recorder::camera_info(RecordTopic topic, std::uint64_t stamp_us, const char* frame,
                             std::uint32_t width, std::uint32_t height, const algo::StereoCalibration& g,
                             double tx_m) {
  static const double kNoDistortion[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  hal::Ros2CameraInfo c;
  c.header = header_at(stamp_us, frame);
  c.width = width;
  c.height = height;
  c.distortion_model = "plumb_bob";
  c.d = Span<const double>(kNoDistortion, 5);
  const double k[9] = {g.focal_px, 0.0, g.cx_px, 0.0, g.fy_px(), g.cy_px, 0.0, 0.0, 1.0};
  for (int i = 0; i < 9; ++i) c.k[i] = k[i];
  const double p[12] = {g.focal_px, 0.0, g.cx_px, tx_m, 0.0, g.fy_px(), g.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0};
  for (int i = 0; i < 12; ++i) c.p[i] = p[i];
  return write(topic, stamp_us, hal::encode_camera_info(c, buffer()));
}

void Recorder::fill_feature_arrays(const RecordView& view, const algo::StereoCalibration& geometry,
                                   const algo::CameraMount& mount) {
  const std::size_t n = view.features.size();
  const bool pixels = view.u_px.size() == n && view.v_px.size() == n && view.strength.size() == n;
  for (std::size_t i = 0; i < n; ++i) {
    const algo::Feature& f = view.features[i];
    if (pixels) {
      u_px_[i] = view.u_px[i];
      v_px_[i] = view.v_px[i];
      strength_[i] = view.strength[i];
    } else {
      strength_[i] = 0.0f;
      if (!project_mm(f.position_mm, geometry, mount, view.pan_rad, view.tilt_rad, &u_px_[i], &v_px_[i])) {
        u_px_[i] = v_px_[i] = -1.0f;
      }
    }
    points_m_[3 * i] = f.position_mm.x_mm / 1000.0;
    points_m_[3 * i + 1] = f.position_mm.y_mm / 1000.0;
    points_m_[3 * i + 2] = f.position_mm.z_mm / 1000.0;
    std::memcpy(&descriptors_[algo::kDescriptorDim * i], f.descriptor.v, sizeof f.descriptor.v);
  }
}

Status Recorder::view_features(const RecordView& view, const algo::StereoCalibration& geometry,
                               const algo::CameraMount& mount) {
  const std::size_t n =
      view.features.size() < kRecordViewFeaturesMax ? view.features.size() : kRecordViewFeaturesMax;
  RecordView v = view;
  v.features = Span<const algo::Feature>(view.features.data(), n);
  fill_feature_arrays(v, geometry, mount);
  hal::HybridlocViewFeatures m;
  m.header = header_at(view.stamp_us, "base_link");
  m.node = view.node;
  m.station = view.station;
  m.view = view.view;
  m.pan_rad = view.pan_rad;
  m.tilt_rad = view.tilt_rad;
  m.descriptor_dim = static_cast<std::uint32_t>(algo::kDescriptorDim);
  m.u_px = Span<const float>(u_px_, n);
  m.v_px = Span<const float>(v_px_, n);
  m.strength = Span<const float>(strength_, n);
  m.points_m = Span<const double>(points_m_, 3 * n);
  m.descriptors = Span<const float>(descriptors_, algo::kDescriptorDim * n);
  HL_TRY(write(RecordTopic::kFeatures, view.stamp_us, hal::encode_view_features(m, buffer())));
  ++views_;
  return Status::kOk;
}

Status Recorder::node_mark(std::uint64_t scan_stamp_us, std::uint64_t now_us, const char* node,
                           std::uint32_t station, std::uint32_t views) {
  hal::HybridlocNodeMark m;
  m.header = header_at(scan_stamp_us, "base_link");
  m.node = node;
  m.station = station;
  m.views = views;
  HL_TRY(write(RecordTopic::kNode, now_us, hal::encode_node_mark(m, buffer())));
  std::size_t i = 0;
  while (i < node_count_ && std::strcmp(node_names_[i], node) != 0) ++i;
  if (i == node_count_ && node_count_ < kRecordMaxNodes) {
    std::memcpy(node_names_[i], node, std::strlen(node) + 1);
    node_stations_[i] = 0;
    ++node_count_;
  }
  if (i < node_count_) node_stations_[i] = station + 1;
  const Status s = file_->sync();
  return s == Status::kOk ? s : fail(s, "syncing the file");
}

}  // namespace hybridloc::firmware
