// Reading ROS 2 messages from CDR (XCDR1 little-endian, as ros2_cdr.h writes them and as ROS 2 bags
// hold them: the encapsulation header 00 01 00 00, each primitive aligned to its size, at most 8,
// counted from the byte after that header). No heap: decoded messages point into the caller's message
// buffer (strings as zero-terminated spans, arrays as CdrF32Array / CdrF64Array read element by
// element), so the buffer must outlive them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::hal {

// A CDR stream over a message's bytes, encapsulation header first (kProtocolError when it is not
// little-endian plain CDR 00 01). The first error sticks: later reads return 0 and status() keeps it
// (kParseError: a field runs past the end; kProtocolError: a string without its zero).
class CdrReader {
 public:
  explicit CdrReader(Span<const std::uint8_t> bytes);

  std::uint8_t get_u8();
  std::uint16_t get_u16();
  std::uint32_t get_u32();
  std::int32_t get_i32();
  float get_f32();
  double get_f64();
  // A string without its terminating zero (the zero is checked, so data() is zero-terminated).
  Span<const char> get_string();
  // A sequence count, checked against the bytes left (count * element_size, after aligning to
  // `alignment`); the stream is left at the first element, aligned.
  std::uint32_t get_count(std::size_t element_size, std::size_t alignment);
  // n raw bytes (a uint8[] sequence's elements).
  Span<const std::uint8_t> get_bytes(std::size_t n);
  void align(std::size_t n);
  void fail(Status s);

  Status status() const { return status_; }
  std::size_t offset() const { return pos_; }  // from the start of the bytes, header included
  std::size_t remaining() const { return bytes_.size() - pos_; }
  const std::uint8_t* cursor() const { return bytes_.data() + pos_; }

 private:
  bool take(std::size_t n);  // aligned or not: checks that n bytes remain
  Span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  Status status_ = Status::kOk;
};

// count little-endian float32 / float64 values in place (no alignment needed of the buffer).
class CdrF32Array {
 public:
  CdrF32Array() = default;
  CdrF32Array(const std::uint8_t* bytes, std::size_t count) : bytes_(bytes), count_(count) {}
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  float operator[](std::size_t i) const;
  // Copies min(size(), out.size()) values; returns how many.
  std::size_t copy_to(Span<float> out) const;

 private:
  const std::uint8_t* bytes_ = nullptr;
  std::size_t count_ = 0;
};

class CdrF64Array {
 public:
  CdrF64Array() = default;
  CdrF64Array(const std::uint8_t* bytes, std::size_t count) : bytes_(bytes), count_(count) {}
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  double operator[](std::size_t i) const;
  std::size_t copy_to(Span<double> out) const;

 private:
  const std::uint8_t* bytes_ = nullptr;
  std::size_t count_ = 0;
};

struct CdrHeader {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  Span<const char> frame_id;
  // The stamp in ns (0 for a negative sec).
  std::uint64_t stamp_ns() const;
};

// sensor_msgs/msg/LaserScan.
struct CdrLaserScan {
  CdrHeader header;
  float angle_min_rad = 0.0f, angle_max_rad = 0.0f, angle_increment_rad = 0.0f;
  float time_increment_s = 0.0f, scan_time_s = 0.0f, range_min_m = 0.0f, range_max_m = 0.0f;
  CdrF32Array ranges_m;
  CdrF32Array intensities;
};

// nav_msgs/msg/Odometry: the pose part (the twist is skipped, but checked to be there).
struct CdrOdometryPose {
  CdrHeader header;
  Span<const char> child_frame_id;
  double position_m[3] = {0.0, 0.0, 0.0};
  double orientation_xyzw[4] = {0.0, 0.0, 0.0, 1.0};
  double covariance0 = 0.0;  // pose covariance [0] (-1: the source gives none)
  double yaw_rad() const;    // the orientation's rotation about z, (-pi, pi]
};

// sensor_msgs/msg/JointState, at most kCdrReaderJointCapacity joints.
constexpr std::size_t kCdrReaderJointCapacity = 16;
struct CdrJointState {
  CdrHeader header;
  std::size_t joints = 0;  // names
  Span<const char> names[kCdrReaderJointCapacity];
  CdrF64Array position, velocity, effort;  // each empty or one per name
  // The position of the joint named `name`; false when absent.
  bool position_of(const char* name, double* out) const;
};

// sensor_msgs/msg/Image.
struct CdrImage {
  CdrHeader header;
  std::uint32_t height = 0, width = 0;
  Span<const char> encoding;  // "mono8", "rgb8", ...
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;
  Span<const std::uint8_t> data;  // height * step bytes (checked)
};

// sensor_msgs/msg/CameraInfo.
struct CdrCameraInfo {
  CdrHeader header;
  std::uint32_t height = 0, width = 0;
  Span<const char> distortion_model;
  CdrF64Array d;
  double k[9] = {}, r[9] = {}, p[12] = {};
  std::uint32_t binning_x = 0, binning_y = 0;
  std::uint32_t roi_x_offset = 0, roi_y_offset = 0, roi_height = 0, roi_width = 0;
  bool roi_do_rectify = false;
};

// hybridloc_msgs/msg/ViewFeatures (docs/recording-format.md).
struct CdrViewFeatures {
  CdrHeader header;
  Span<const char> node;
  std::uint32_t station = 0, view = 0;
  double pan_rad = 0.0, tilt_rad = 0.0;
  std::uint32_t descriptor_dim = 0;
  std::size_t features = 0;  // u_px, v_px, strength and points have this many (checked)
  CdrF32Array u_px, v_px, strength;
  CdrF64Array points_m;     // x, y, z per feature
  CdrF32Array descriptors;  // features * descriptor_dim (checked)
};

// hybridloc_msgs/msg/NodeMark.
struct CdrNodeMark {
  CdrHeader header;
  Span<const char> node;
  std::uint32_t station = 0;
  std::uint32_t views = 0;
};

// Each decodes a whole message (trailing bytes past the last field are allowed, as CDR pads). On error
// *out is unspecified: kProtocolError (not little-endian CDR, a string without its zero, counts that
// disagree, more joints than kCdrReaderJointCapacity: kCapacityExceeded) or kParseError (cut short).
Status decode_laser_scan(Span<const std::uint8_t> bytes, CdrLaserScan* out);
Status decode_odometry_pose(Span<const std::uint8_t> bytes, CdrOdometryPose* out);
Status decode_joint_state(Span<const std::uint8_t> bytes, CdrJointState* out);
Status decode_image(Span<const std::uint8_t> bytes, CdrImage* out);
Status decode_camera_info(Span<const std::uint8_t> bytes, CdrCameraInfo* out);
Status decode_view_features(Span<const std::uint8_t> bytes, CdrViewFeatures* out);
Status decode_node_mark(Span<const std::uint8_t> bytes, CdrNodeMark* out);

// s equals the zero-terminated `text`.
bool cdr_string_equals(Span<const char> s, const char* text);

}  // namespace hybridloc::hal
