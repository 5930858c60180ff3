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
#include "hybridloc/hal/scan_merger.h"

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
  void put_f64_sequence(Span<const double> values);
  void put_u8_sequence(Span<const std::uint8_t> values);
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

// Capacities of the messages below (kInvalidArgument past them).
constexpr std::size_t kCdrEncodingCapacity = 32;         // image encoding, distortion model (bytes)
constexpr std::size_t kCdrImageDataCapacity = 1u << 24;  // bytes of one Image's data
constexpr std::size_t kCdrDistortionCapacity = 16;       // CameraInfo D coefficients
constexpr std::size_t kCdrJointCapacity = 8;             // joints of one JointState
constexpr std::size_t kCdrJointNameCapacity = 32;        // bytes of a joint name
constexpr std::size_t kCdrNodeNameCapacity = 15;         // bytes of a hybridloc node name
constexpr std::size_t kCdrViewFeaturesCapacity = 2048;   // features of one ViewFeatures
constexpr std::size_t kCdrDescriptorDimCapacity = 64;    // values per descriptor

// sensor_msgs/msg/Image.
struct Ros2Image {
  Ros2Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  const char* encoding = "mono8";  // at most kCdrEncodingCapacity bytes
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;         // bytes per row
  Span<const std::uint8_t> data;  // exactly height * step bytes, at most kCdrImageDataCapacity
};

// sensor_msgs/msg/RegionOfInterest.
struct Ros2RegionOfInterest {
  std::uint32_t x_offset = 0;
  std::uint32_t y_offset = 0;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  bool do_rectify = false;
};

// sensor_msgs/msg/CameraInfo.
struct Ros2CameraInfo {
  Ros2Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  const char* distortion_model = "plumb_bob";  // at most kCdrEncodingCapacity bytes
  Span<const double> d;                        // at most kCdrDistortionCapacity
  double k[9] = {};                            // row-major 3x3
  double r[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  double p[12] = {};  // row-major 3x4
  std::uint32_t binning_x = 0;
  std::uint32_t binning_y = 0;
  Ros2RegionOfInterest roi;
};

// sensor_msgs/msg/JointState. position, velocity and effort are each empty or one per name.
struct Ros2JointState {
  Ros2Header header;
  Span<const char* const> names;  // at most kCdrJointCapacity, each at most kCdrJointNameCapacity bytes
  Span<const double> position;
  Span<const double> velocity;
  Span<const double> effort;
};

// hybridloc_msgs/msg/ViewFeatures (docs/recording-format.md). n = u_px.size() features: v_px and
// strength n values, points_m 3 * n (x, y, z of each), descriptors n * descriptor_dim.
struct HybridlocViewFeatures {
  Ros2Header header;
  const char* node = "";  // 1..kCdrNodeNameCapacity bytes
  std::uint32_t station = 0;
  std::uint32_t view = 0;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  std::uint32_t descriptor_dim = 36;  // 1..kCdrDescriptorDimCapacity
  Span<const float> u_px;             // at most kCdrViewFeaturesCapacity
  Span<const float> v_px;
  Span<const float> strength;
  Span<const double> points_m;
  Span<const float> descriptors;
};

// hybridloc_msgs/msg/NodeMark (docs/recording-format.md).
struct HybridlocNodeMark {
  Ros2Header header;
  const char* node = "";  // 1..kCdrNodeNameCapacity bytes
  std::uint32_t station = 0;
  std::uint32_t views = 0;
};

// As encode_laser_scan: the bytes written, kBufferTooSmall when `out` is short, kInvalidArgument for a
// string or a sequence past its capacity, sizes that do not agree, or an empty node name.
Result<std::size_t> encode_image(const Ros2Image& msg, Span<std::uint8_t> out);
Result<std::size_t> encode_camera_info(const Ros2CameraInfo& msg, Span<std::uint8_t> out);
Result<std::size_t> encode_joint_state(const Ros2JointState& msg, Span<std::uint8_t> out);
Result<std::size_t> encode_view_features(const HybridlocViewFeatures& msg, Span<std::uint8_t> out);
Result<std::size_t> encode_node_mark(const HybridlocNodeMark& msg, Span<std::uint8_t> out);

// Upper bounds of those encodings (every string at its capacity, every alignment padded at most).
constexpr std::size_t cdr_image_max_size(std::size_t data_bytes) {
  return kCdrEncapsulationSize + kCdrHeaderMaxSize + 8 + 4 + kCdrEncodingCapacity + 1 + 1 + 3 + 4 + 4 +
         data_bytes;
}
constexpr std::size_t kCdrCameraInfoMaxSize = kCdrEncapsulationSize + kCdrHeaderMaxSize + 8 + 4 +
                                              kCdrEncodingCapacity + 1 + 3 + 4 + 4 +
                                              8 * kCdrDistortionCapacity + 8 * (9 + 9 + 12) + 8 + 16 + 1;
constexpr std::size_t cdr_joint_state_max_size(std::size_t joints) {
  return kCdrEncapsulationSize + kCdrHeaderMaxSize + 4 + joints * (4 + kCdrJointNameCapacity + 1 + 3) +
         3 * (4 + 4 + 8 * joints);
}
constexpr std::size_t kCdrJointStateMaxSize = cdr_joint_state_max_size(kCdrJointCapacity);
constexpr std::size_t cdr_view_features_max_size(std::size_t features, std::size_t descriptor_dim) {
  return kCdrEncapsulationSize + kCdrHeaderMaxSize + 4 + kCdrNodeNameCapacity + 1 + 3 + 8 + 4 + 16 + 4 +
         3 * (4 + 4 * features) + 4 + 4 + 24 * features + 4 + 4 * features * descriptor_dim;
}
constexpr std::size_t kCdrNodeMarkMaxSize =
    kCdrEncapsulationSize + kCdrHeaderMaxSize + 4 + kCdrNodeNameCapacity + 1 + 3 + 8;

extern const char kRos2ImageSchemaName[];  // "sensor_msgs/msg/Image"
extern const char kRos2ImageSchema[];
extern const char kRos2CameraInfoSchemaName[];  // "sensor_msgs/msg/CameraInfo"
extern const char kRos2CameraInfoSchema[];
extern const char kRos2JointStateSchemaName[];  // "sensor_msgs/msg/JointState"
extern const char kRos2JointStateSchema[];
extern const char kHybridlocViewFeaturesSchemaName[];  // "hybridloc_msgs/msg/ViewFeatures"
extern const char kHybridlocViewFeaturesSchema[];
extern const char kHybridlocNodeMarkSchemaName[];  // "hybridloc_msgs/msg/NodeMark"
extern const char kHybridlocNodeMarkSchema[];

// The /scan LaserScan of docs/recording-format.md: kScanBins bins of 0.25 deg, bin i at bearing
// kScanAngleMinRad + i * kScanAngleIncrementRad (angle_max = kScanAngleMinRad + (kScanBins - 1) *
// increment = pi - increment).
constexpr std::size_t kScanBins = 1440;
constexpr double kScanAngleMinRad = -kPi;
constexpr double kScanAngleIncrementRad = 2.0 * kPi / static_cast<double>(kScanBins);
static_assert(kScanBins <= kCdrScanRangesCapacity, "a /scan must fit one LaserScan");

// A merged scan's points (robot frame, mm) -> ranges_m (exactly kScanBins values): each point goes to
// the bin nearest its bearing atan2(y, x) (rounded: the bearing error is at most half an increment,
// 0.125 deg; bearing +pi and -pi are both bin 0), a bin keeps its nearest point's range in metres, and a
// bin without a point holds +inf. Points at the origin are skipped. kInvalidArgument for another
// ranges_m size; kNonFiniteInput for a non-finite point (ranges_m is then all +inf).
Status scan_points_to_ranges(Span<const MergedPoint> points, Span<float> ranges_m);

// The ros2msg schema texts (zero-terminated).
extern const char kRos2LaserScanSchemaName[];  // "sensor_msgs/msg/LaserScan"
extern const char kRos2LaserScanSchema[];
extern const char kRos2OdometrySchemaName[];  // "nav_msgs/msg/Odometry"
extern const char kRos2OdometrySchema[];

}  // namespace hybridloc::hal
