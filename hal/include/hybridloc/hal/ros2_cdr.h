// ROS 2 messages as CDR (XCDR1, little-endian: the encapsulation header 00 01 00 00, then the fields;
// a primitive of N bytes is aligned to N, at most 8, relative to the first byte after the header;
// strings are `u32 length including the terminating zero, bytes, zero`; sequences `u32 count,
// elements`; fixed arrays have no count). Encoded into caller buffers, no heap.
//
// Also the `ros2msg` schema text of each type as ROS 2 bags store it: the type's .msg definition, then
// each type it uses after a line of 80 '=' and a line `MSG: pkg/Type`.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"

namespace hybridloc::hal {

constexpr std::size_t kCdrEncapsulationSize = 4;
constexpr std::size_t kCdrFrameIdCapacity = 64;       // bytes of a frame id, terminating zero excluded
constexpr std::size_t kCdrScanRangesCapacity = 2048;  // ranges (and intensities) of one LaserScan
constexpr std::size_t kCdrCovarianceSize = 36;        // 6x6 row-major, float64

// A CDR stream over a caller buffer. The first error (kBufferTooSmall) sticks: later writes do nothing
// and finish() returns it.
class CdrWriter {
 public:
  explicit CdrWriter(Span<std::uint8_t> out);
  void put_u8(std::uint8_t v);
  void put_u32(std::uint32_t v);
  void put_i32(std::int32_t v);
  void put_f32(float v);
  void put_f64(double v);
  // `length` bytes of s (no zero among them), written as a CDR string.
  void put_string(const char* s, std::size_t length);
  // Zero-terminated; kInvalidArgument when longer than `capacity`.
  void put_cstring(const char* s, std::size_t capacity);
  void put_f32_sequence(Span<const float> values);
  void put_f64_array(Span<const double> values);  // fixed-size array: no count
  void fail(Status s);
  // Bytes written, header included, or the first error.
  Result<std::size_t> finish() const;

 private:
  void align(std::size_t n);
  bool reserve(std::size_t n);
  Span<std::uint8_t> out_;
  std::size_t size_ = 0;
  Status status_ = Status::kOk;
};

struct Ros2Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

struct Ros2Header {
  Ros2Time stamp;
  const char* frame_id = "";  // zero-terminated, at most kCdrFrameIdCapacity bytes
};

// sensor_msgs/msg/LaserScan.
struct Ros2LaserScan {
  Ros2Header header;
  float angle_min_rad = 0.0f;
  float angle_max_rad = 0.0f;
  float angle_increment_rad = 0.0f;
  float time_increment_s = 0.0f;
  float scan_time_s = 0.0f;
  float range_min_m = 0.0f;
  float range_max_m = 0.0f;
  Span<const float> ranges_m;     // at most kCdrScanRangesCapacity
  Span<const float> intensities;  // empty or at most kCdrScanRangesCapacity
};

// nav_msgs/msg/Odometry.
struct Ros2Odometry {
  Ros2Header header;
  const char* child_frame_id = "";
  double position_m[3] = {0.0, 0.0, 0.0};             // x, y, z
  double orientation_xyzw[4] = {0.0, 0.0, 0.0, 1.0};  // unit quaternion
  double pose_covariance[kCdrCovarianceSize] = {};
  double linear_mps[3] = {0.0, 0.0, 0.0};
  double angular_radps[3] = {0.0, 0.0, 0.0};
  double twist_covariance[kCdrCovarianceSize] = {};
};

// Encodes into `out`; returns the bytes written (encapsulation header included). kBufferTooSmall when
// `out` is short; kInvalidArgument for a frame id past its capacity or more ranges than the capacity.
Result<std::size_t> encode_laser_scan(const Ros2LaserScan& msg, Span<std::uint8_t> out);
Result<std::size_t> encode_odometry(const Ros2Odometry& msg, Span<std::uint8_t> out);

// Upper bounds of the encodings, for buffers.
constexpr std::size_t kCdrHeaderMaxSize = 4 + 4 + 4 + kCdrFrameIdCapacity + 1 + 3;
constexpr std::size_t kCdrLaserScanMaxSize =
    kCdrEncapsulationSize + kCdrHeaderMaxSize + 7 * 4 + 2 * (4 + 4 * kCdrScanRangesCapacity);
constexpr std::size_t kCdrOdometryMaxSize =
    kCdrEncapsulationSize + kCdrHeaderMaxSize + 4 + kCdrFrameIdCapacity + 1 + 7 + 8 * (7 + 36 + 6 + 36);

// The ros2msg schema texts (zero-terminated).
extern const char kRos2LaserScanSchemaName[];  // "sensor_msgs/msg/LaserScan"
extern const char kRos2LaserScanSchema[];
extern const char kRos2OdometrySchemaName[];  // "nav_msgs/msg/Odometry"
extern const char kRos2OdometrySchema[];

}  // namespace hybridloc::hal
