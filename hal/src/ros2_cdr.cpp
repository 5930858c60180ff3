#include "hybridloc/hal/ros2_cdr.h"

#include <cstring>

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal {
namespace {

constexpr std::uint8_t kEncapsulationLittleEndian[kCdrEncapsulationSize] = {0x00, 0x01, 0x00, 0x00};

// Length of s when it is at most `capacity` bytes, else capacity + 1.
std::size_t bounded_length(const char* s, std::size_t capacity) {
  std::size_t n = 0;
  while (n <= capacity && s[n] != '\0') ++n;
  return n;
}

void put_header(CdrWriter& w, const Ros2Header& h) {
  w.put_i32(h.stamp.sec);
  w.put_u32(h.stamp.nanosec);
  w.put_cstring(h.frame_id, kCdrFrameIdCapacity);
}

}  // namespace

CdrWriter::CdrWriter(Span<std::uint8_t> out) : out_(out) {
  if (reserve(kCdrEncapsulationSize)) {
    std::memcpy(out_.data(), kEncapsulationLittleEndian, kCdrEncapsulationSize);
    size_ = kCdrEncapsulationSize;
  }
}

bool CdrWriter::reserve(std::size_t n) {
  if (!ok(status_)) return false;
  if (n > out_.size() - size_) {
    status_ = Status::kBufferTooSmall;
    return false;
  }
  return true;
}

void CdrWriter::fail(Status s) {
  if (ok(status_)) status_ = s;
}

// Pads with zeros to a multiple of n counted from the end of the encapsulation header.
void CdrWriter::align(std::size_t n) {
  const std::size_t body = size_ - kCdrEncapsulationSize;
  const std::size_t pad = (n - body % n) % n;
  if (!reserve(pad)) return;
  for (std::size_t i = 0; i < pad; ++i) out_[size_++] = 0;
}

void CdrWriter::put_u8(std::uint8_t v) {
  if (!reserve(1)) return;
  out_[size_++] = v;
}

void CdrWriter::put_u32(std::uint32_t v) {
  align(4);
  if (!reserve(4)) return;
  put_u32_le(out_.data() + size_, v);
  size_ += 4;
}

void CdrWriter::put_i32(std::int32_t v) {
  put_u32(static_cast<std::uint32_t>(v));
}

void CdrWriter::put_f32(float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof(bits));
  put_u32(bits);
}

void CdrWriter::put_f64(double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof(bits));
  align(8);
  if (!reserve(8)) return;
  put_u32_le(out_.data() + size_, static_cast<std::uint32_t>(bits));
  put_u32_le(out_.data() + size_ + 4, static_cast<std::uint32_t>(bits >> 32));
  size_ += 8;
}

void CdrWriter::put_string(const char* s, std::size_t length) {
  put_u32(static_cast<std::uint32_t>(length + 1));
  if (!reserve(length + 1)) return;
  if (length > 0) std::memcpy(out_.data() + size_, s, length);
  size_ += length;
  out_[size_++] = 0;
}

void CdrWriter::put_cstring(const char* s, std::size_t capacity) {
  if (s == nullptr) return fail(Status::kInvalidArgument);
  const std::size_t n = bounded_length(s, capacity);
  if (n > capacity) return fail(Status::kInvalidArgument);
  put_string(s, n);
}

void CdrWriter::put_f32_sequence(Span<const float> values) {
  put_u32(static_cast<std::uint32_t>(values.size()));
  for (const float v : values) put_f32(v);
}

void CdrWriter::put_f64_array(Span<const double> values) {
  for (const double v : values) put_f64(v);
}

Result<std::size_t> CdrWriter::finish() const {
  if (!ok(status_)) return status_;
  return size_;
}

Result<std::size_t> encode_laser_scan(const Ros2LaserScan& msg, Span<std::uint8_t> out) {
  if (msg.ranges_m.size() > kCdrScanRangesCapacity || msg.intensities.size() > kCdrScanRangesCapacity) {
    return Status::kInvalidArgument;
  }
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_f32(msg.angle_min_rad);
  w.put_f32(msg.angle_max_rad);
  w.put_f32(msg.angle_increment_rad);
  w.put_f32(msg.time_increment_s);
  w.put_f32(msg.scan_time_s);
  w.put_f32(msg.range_min_m);
  w.put_f32(msg.range_max_m);
  w.put_f32_sequence(msg.ranges_m);
  w.put_f32_sequence(msg.intensities);
  return w.finish();
}

Result<std::size_t> encode_odometry(const Ros2Odometry& msg, Span<std::uint8_t> out) {
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_cstring(msg.child_frame_id, kCdrFrameIdCapacity);
  w.put_f64_array(msg.position_m);
  w.put_f64_array(msg.orientation_xyzw);
  w.put_f64_array(msg.pose_covariance);
  w.put_f64_array(msg.linear_mps);
  w.put_f64_array(msg.angular_radps);
  w.put_f64_array(msg.twist_covariance);
  return w.finish();
}

// The definitions of the types, their fields as in ROS 2 (Humble and later), without comments.
#define HL_ROS2_SEPARATOR "================================================================================\n"
#define HL_ROS2_TIME_MSG           \
  "MSG: builtin_interfaces/Time\n" \
  "int32 sec\n"                    \
  "uint32 nanosec\n"
#define HL_ROS2_HEADER_MSG          \
  "MSG: std_msgs/Header\n"          \
  "builtin_interfaces/Time stamp\n" \
  "string frame_id\n"

const char kRos2LaserScanSchemaName[] = "sensor_msgs/msg/LaserScan";
const char kRos2LaserScanSchema[] =
    "std_msgs/Header header\n"
    "\n"
    "float32 angle_min\n"
    "float32 angle_max\n"
    "float32 angle_increment\n"
    "\n"
    "float32 time_increment\n"
    "\n"
    "float32 scan_time\n"
    "\n"
    "float32 range_min\n"
    "float32 range_max\n"
    "\n"
    "float32[] ranges\n"
    "float32[] intensities\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG;

const char kRos2OdometrySchemaName[] = "nav_msgs/msg/Odometry";
const char kRos2OdometrySchema[] =
    "std_msgs/Header header\n"
    "string child_frame_id\n"
    "geometry_msgs/PoseWithCovariance pose\n"
    "geometry_msgs/TwistWithCovariance twist\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/PoseWithCovariance\n"
    "Pose pose\n"
    "float64[36] covariance\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/Pose\n"
    "Point position\n"
    "Quaternion orientation\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/Point\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/TwistWithCovariance\n"
    "Twist twist\n"
    "float64[36] covariance\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/Twist\n"
    "Vector3 linear\n"
    "Vector3 angular\n"
    "\n" HL_ROS2_SEPARATOR
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n";

#undef HL_ROS2_SEPARATOR
#undef HL_ROS2_TIME_MSG
#undef HL_ROS2_HEADER_MSG

}  // namespace hybridloc::hal

namespace hybridloc::hal {

// Stubs: implemented in the next commit.
void CdrWriter::put_f64_sequence(Span<const double> values) {
  put_u32(static_cast<std::uint32_t>(values.size()));
  for (const double v : values) put_f64(v);
}
void CdrWriter::put_u8_sequence(Span<const std::uint8_t> values) {
  put_u32(static_cast<std::uint32_t>(values.size()));
  for (const std::uint8_t v : values) put_u8(v);
}
Result<std::size_t> encode_image(const Ros2Image&, Span<std::uint8_t>) {
  return Status::kInvalidArgument;
}
Result<std::size_t> encode_camera_info(const Ros2CameraInfo&, Span<std::uint8_t>) {
  return Status::kInvalidArgument;
}
Result<std::size_t> encode_joint_state(const Ros2JointState&, Span<std::uint8_t>) {
  return Status::kInvalidArgument;
}
Result<std::size_t> encode_view_features(const HybridlocViewFeatures&, Span<std::uint8_t>) {
  return Status::kInvalidArgument;
}
Result<std::size_t> encode_node_mark(const HybridlocNodeMark&, Span<std::uint8_t>) {
  return Status::kInvalidArgument;
}
Status scan_points_to_ranges(Span<const MergedPoint>, Span<float>) {
  return Status::kInvalidArgument;
}
const char kRos2ImageSchemaName[] = "sensor_msgs/msg/Image";
const char kRos2ImageSchema[] = "";
const char kRos2CameraInfoSchemaName[] = "sensor_msgs/msg/CameraInfo";
const char kRos2CameraInfoSchema[] = "";
const char kRos2JointStateSchemaName[] = "sensor_msgs/msg/JointState";
const char kRos2JointStateSchema[] = "";
const char kHybridlocViewFeaturesSchemaName[] = "hybridloc_msgs/msg/ViewFeatures";
const char kHybridlocViewFeaturesSchema[] = "";
const char kHybridlocNodeMarkSchemaName[] = "hybridloc_msgs/msg/NodeMark";
const char kHybridlocNodeMarkSchema[] = "";

}  // namespace hybridloc::hal
