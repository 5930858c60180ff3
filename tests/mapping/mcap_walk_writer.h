// Test helper: MCAP recordings written with hal::McapWriter and CDR encoded by hand with hal::CdrWriter
// (the topics and messages of docs/recording-format.md, "MCAP recordings"), into memory or a file.
// Header-only; used by tests/mapping and tests/hal/test_mcap_reader.cpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hybridloc/hal/mcap_writer.h"
#include "hybridloc/hal/ros2_cdr.h"

namespace hybridloc::test {

using McapBytes = std::vector<std::uint8_t>;

class VectorByteSink final : public hal::ByteSink {
 public:
  Status write(Span<const std::uint8_t> bytes) override {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
    return Status::kOk;
  }
  McapBytes bytes_;
};

inline void cdr_header(hal::CdrWriter& w, std::uint64_t stamp_ns, const char* frame) {
  w.put_i32(static_cast<std::int32_t>(stamp_ns / 1000000000ull));
  w.put_u32(static_cast<std::uint32_t>(stamp_ns % 1000000000ull));
  w.put_cstring(frame, 64);
}

inline McapBytes cdr_finish(const hal::CdrWriter& w, McapBytes& buf) {
  const Result<std::size_t> n = w.finish();
  buf.resize(n.ok() ? n.value() : 0);
  return buf;
}

// ranges over 1440 bins from -pi (ROS: ranges[i] at angle_min + i * increment).
inline McapBytes cdr_laser_scan(std::uint64_t stamp_ns, const std::vector<float>& ranges_m) {
  hal::Ros2LaserScan s;
  s.header.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1000000000ull);
  s.header.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000ull);
  s.header.frame_id = "base_link";
  s.angle_min_rad = static_cast<float>(-M_PI);
  s.angle_increment_rad = static_cast<float>(2.0 * M_PI / 1440.0);
  s.angle_max_rad = static_cast<float>(-M_PI + 1439.0 * 2.0 * M_PI / 1440.0);
  s.range_min_m = 0.05f;
  s.range_max_m = 30.0f;
  s.ranges_m = Span<const float>(ranges_m.data(), ranges_m.size());
  McapBytes buf(hal::kCdrLaserScanMaxSize);
  const Result<std::size_t> n = hal::encode_laser_scan(s, Span<std::uint8_t>(buf.data(), buf.size()));
  buf.resize(n.ok() ? n.value() : 0);
  return buf;
}

// Points (robot frame, mm) into the 1440 bins: the nearest point of each bin.
inline std::vector<float> ranges_of_points(const std::vector<std::pair<double, double>>& points_mm) {
  const double inc = 2.0 * M_PI / 1440.0;
  std::vector<float> ranges(1440, INFINITY);
  for (const auto& p : points_mm) {
    long bin = std::lround((std::atan2(p.second, p.first) + M_PI) / inc);
    if (bin >= 1440) bin -= 1440;
    const float r = static_cast<float>(std::hypot(p.first, p.second) / 1000.0);
    if (r < ranges[static_cast<std::size_t>(bin)]) ranges[static_cast<std::size_t>(bin)] = r;
  }
  return ranges;
}

inline McapBytes cdr_odometry(std::uint64_t stamp_ns, double x_m, double y_m, double yaw_rad) {
  hal::Ros2Odometry o;
  o.header.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1000000000ull);
  o.header.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000ull);
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.position_m[0] = x_m;
  o.position_m[1] = y_m;
  o.orientation_xyzw[2] = std::sin(yaw_rad / 2.0);
  o.orientation_xyzw[3] = std::cos(yaw_rad / 2.0);
  o.pose_covariance[0] = -1.0;
  McapBytes buf(hal::kCdrOdometryMaxSize);
  const Result<std::size_t> n = hal::encode_odometry(o, Span<std::uint8_t>(buf.data(), buf.size()));
  buf.resize(n.ok() ? n.value() : 0);
  return buf;
}

inline McapBytes cdr_joint_state(std::uint64_t stamp_ns, double pan_rad, double tilt_rad) {
  McapBytes buf(512);
  hal::CdrWriter w(Span<std::uint8_t>(buf.data(), buf.size()));
  cdr_header(w, stamp_ns, "");
  w.put_u32(2);
  w.put_cstring("pan", 32);
  w.put_cstring("tilt", 32);
  const double pos[2] = {pan_rad, tilt_rad};
  w.put_u32(2);
  w.put_f64_array(Span<const double>(pos, 2));
  w.put_u32(0);
  w.put_u32(0);
  return cdr_finish(w, buf);
}

inline McapBytes cdr_image(std::uint64_t stamp_ns, const char* frame, int width, int height,
                           const std::vector<std::uint8_t>& pixels) {
  McapBytes buf(pixels.size() + 256);
  hal::CdrWriter w(Span<std::uint8_t>(buf.data(), buf.size()));
  cdr_header(w, stamp_ns, frame);
  w.put_u32(static_cast<std::uint32_t>(height));
  w.put_u32(static_cast<std::uint32_t>(width));
  w.put_cstring("mono8", 32);
  w.put_u8(0);
  w.put_u32(static_cast<std::uint32_t>(width));
  w.put_u32(static_cast<std::uint32_t>(pixels.size()));
  for (std::uint8_t p : pixels) w.put_u8(p);
  return cdr_finish(w, buf);
}

inline McapBytes cdr_camera_info(std::uint64_t stamp_ns, const char* frame, int width, int height,
                                 double f_px, double cx, double cy, double tx_m) {
  McapBytes buf(1024);
  hal::CdrWriter w(Span<std::uint8_t>(buf.data(), buf.size()));
  cdr_header(w, stamp_ns, frame);
  w.put_u32(static_cast<std::uint32_t>(height));
  w.put_u32(static_cast<std::uint32_t>(width));
  w.put_cstring("plumb_bob", 32);
  w.put_u32(0);
  const double k[9] = {f_px, 0, cx, 0, f_px, cy, 0, 0, 1};
  const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double p[12] = {f_px, 0, cx, -f_px * tx_m, 0, f_px, cy, 0, 0, 0, 1, 0};
  w.put_f64_array(Span<const double>(k, 9));
  w.put_f64_array(Span<const double>(r, 9));
  w.put_f64_array(Span<const double>(p, 12));
  for (int i = 0; i < 6; ++i) w.put_u32(0);
  w.put_u8(0);
  return cdr_finish(w, buf);
}

struct TestFeature {
  float u_px = 0.0f, v_px = 0.0f, strength = 0.0f;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  std::vector<float> descriptor;  // descriptor_dim values
};

inline McapBytes cdr_view_features(std::uint64_t stamp_ns, const char* node, std::uint32_t station,
                                   std::uint32_t view, double pan_rad, double tilt_rad, std::uint32_t dim,
                                   const std::vector<TestFeature>& features) {
  McapBytes buf(512 + features.size() * (40 + 4 * dim));
  hal::CdrWriter w(Span<std::uint8_t>(buf.data(), buf.size()));
  cdr_header(w, stamp_ns, "base_link");
  w.put_cstring(node, 15);
  w.put_u32(station);
  w.put_u32(view);
  w.put_f64(pan_rad);
  w.put_f64(tilt_rad);
  w.put_u32(dim);
  std::vector<float> u, v, s, d;
  std::vector<double> pts;
  for (const TestFeature& f : features) {
    u.push_back(f.u_px);
    v.push_back(f.v_px);
    s.push_back(f.strength);
    pts.insert(pts.end(), {f.x_m, f.y_m, f.z_m});
    for (std::uint32_t i = 0; i < dim; ++i) d.push_back(i < f.descriptor.size() ? f.descriptor[i] : 0.0f);
  }
  w.put_f32_sequence(Span<const float>(u.data(), u.size()));
  w.put_f32_sequence(Span<const float>(v.data(), v.size()));
  w.put_f32_sequence(Span<const float>(s.data(), s.size()));
  w.put_u32(static_cast<std::uint32_t>(features.size()));
  w.put_f64_array(Span<const double>(pts.data(), pts.size()));
  w.put_f32_sequence(Span<const float>(d.data(), d.size()));
  return cdr_finish(w, buf);
}

inline McapBytes cdr_node_mark(std::uint64_t stamp_ns, const char* node, std::uint32_t station,
                               std::uint32_t views) {
  McapBytes buf(256);
  hal::CdrWriter w(Span<std::uint8_t>(buf.data(), buf.size()));
  cdr_header(w, stamp_ns, "base_link");
  w.put_cstring(node, 15);
  w.put_u32(station);
  w.put_u32(views);
  return cdr_finish(w, buf);
}

// A walk as the firmware records it: channels for every topic of the doc, messages in its order.
class McapWalkWriter {
 public:
  enum Channel : std::uint16_t {
    kScan = 1,
    kOdom,
    kJoints,
    kLeft,
    kRight,
    kLeftInfo,
    kRightInfo,
    kFeatures,
    kNode
  };

  explicit McapWalkWriter(bool odometry = true) : writer_(sink_), odometry_(odometry) {
    (void)writer_.open("ros2", "hybridloc tests");
    const char* names[] = {"sensor_msgs/msg/LaserScan",  "nav_msgs/msg/Odometry",
                           "sensor_msgs/msg/JointState", "sensor_msgs/msg/Image",
                           "sensor_msgs/msg/CameraInfo", "hybridloc_msgs/msg/ViewFeatures",
                           "hybridloc_msgs/msg/NodeMark"};
    for (std::uint16_t i = 0; i < 7; ++i) {
      const std::uint8_t text[] = {'#'};
      (void)writer_.add_schema(static_cast<std::uint16_t>(i + 1), names[i], "ros2msg",
                               Span<const std::uint8_t>(text, 1));
    }
    add(kScan, 1, "/scan");
    if (odometry_) add(kOdom, 2, "/odom");
    add(kJoints, 3, "/pan_tilt/joint_states");
    add(kLeft, 4, "/stereo/left/image_rect");
    add(kRight, 4, "/stereo/right/image_rect");
    add(kLeftInfo, 5, "/stereo/left/camera_info");
    add(kRightInfo, 5, "/stereo/right/camera_info");
    add(kFeatures, 6, "/hybridloc/features");
    add(kNode, 7, "/hybridloc/node");
  }

  void message(std::uint16_t channel, std::uint64_t stamp_ns, const McapBytes& data) {
    (void)writer_.write_message(channel, seq_[channel]++, stamp_ns, stamp_ns,
                                Span<const std::uint8_t>(data.data(), data.size()));
  }

  // /odom (when recorded with odometry) then /scan, at the odometry pose (x_mm, y_mm, theta).
  void scan(std::uint64_t stamp_ns, double x_mm, double y_mm, double theta_rad,
            const std::vector<std::pair<double, double>>& points_mm) {
    if (odometry_) message(kOdom, stamp_ns, cdr_odometry(stamp_ns, x_mm / 1000.0, y_mm / 1000.0, theta_rad));
    message(kScan, stamp_ns, cdr_laser_scan(stamp_ns, ranges_of_points(points_mm)));
  }

  // One view of a sweep: joints, the images and camera infos (when given), the features.
  void view(std::uint64_t stamp_ns, const char* node, std::uint32_t station, std::uint32_t k, double pan_rad,
            double tilt_rad, const std::vector<TestFeature>& features,
            const std::vector<std::uint8_t>* image = nullptr, int width = 0, int height = 0) {
    message(kJoints, stamp_ns, cdr_joint_state(stamp_ns, pan_rad, tilt_rad));
    if (image != nullptr) {
      message(kLeft, stamp_ns, cdr_image(stamp_ns, "stereo_left_optical", width, height, *image));
      message(kRight, stamp_ns, cdr_image(stamp_ns, "stereo_right_optical", width, height, *image));
      message(kLeftInfo, stamp_ns,
              cdr_camera_info(stamp_ns, "stereo_left_optical", width, height, 100, 2, 2, 0));
      message(kRightInfo, stamp_ns,
              cdr_camera_info(stamp_ns, "stereo_right_optical", width, height, 100, 2, 2, 0.12));
    }
    message(kFeatures, stamp_ns,
            cdr_view_features(stamp_ns, node, station, k, pan_rad, tilt_rad, 36, features));
  }

  void mark(std::uint64_t stamp_ns, const char* node, std::uint32_t station, std::uint32_t views,
            std::uint64_t scan_stamp_ns) {
    message(kNode, stamp_ns, cdr_node_mark(scan_stamp_ns, node, station, views));
  }

  McapBytes close() {
    (void)writer_.close();
    return sink_.bytes_;
  }
  const McapBytes& bytes() const { return sink_.bytes_; }

 private:
  void add(std::uint16_t id, std::uint16_t schema, const char* topic) {
    (void)writer_.add_channel(id, schema, topic, "cdr");
  }
  VectorByteSink sink_;
  hal::McapWriter writer_;
  bool odometry_;
  std::uint32_t seq_[16] = {};
};

inline bool write_file(const std::string& path, const McapBytes& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace hybridloc::test
