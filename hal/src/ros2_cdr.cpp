#include "hybridloc/hal/ros2_cdr.h"

#include <cmath>
#include <cstring>
#include <limits>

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

void CdrWriter::put_f64_sequence(Span<const double> values) {
  put_u32(static_cast<std::uint32_t>(values.size()));
  put_f64_array(values);
}

void CdrWriter::put_u8_sequence(Span<const std::uint8_t> values) {
  put_u32(static_cast<std::uint32_t>(values.size()));
  if (values.empty() || !reserve(values.size())) return;
  std::memcpy(out_.data() + size_, values.data(), values.size());
  size_ += values.size();
}

Result<std::size_t> encode_image(const Ros2Image& msg, Span<std::uint8_t> out) {
  const std::uint64_t expected = static_cast<std::uint64_t>(msg.height) * msg.step;
  if (msg.data.size() > kCdrImageDataCapacity || msg.data.size() != expected) return Status::kInvalidArgument;
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_u32(msg.height);
  w.put_u32(msg.width);
  w.put_cstring(msg.encoding, kCdrEncodingCapacity);
  w.put_u8(msg.is_bigendian);
  w.put_u32(msg.step);
  w.put_u8_sequence(msg.data);
  return w.finish();
}

Result<std::size_t> encode_camera_info(const Ros2CameraInfo& msg, Span<std::uint8_t> out) {
  if (msg.d.size() > kCdrDistortionCapacity) return Status::kInvalidArgument;
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_u32(msg.height);
  w.put_u32(msg.width);
  w.put_cstring(msg.distortion_model, kCdrEncodingCapacity);
  w.put_f64_sequence(msg.d);
  w.put_f64_array(msg.k);
  w.put_f64_array(msg.r);
  w.put_f64_array(msg.p);
  w.put_u32(msg.binning_x);
  w.put_u32(msg.binning_y);
  w.put_u32(msg.roi.x_offset);
  w.put_u32(msg.roi.y_offset);
  w.put_u32(msg.roi.height);
  w.put_u32(msg.roi.width);
  w.put_u8(msg.roi.do_rectify ? 1 : 0);
  return w.finish();
}

Result<std::size_t> encode_joint_state(const Ros2JointState& msg, Span<std::uint8_t> out) {
  const std::size_t n = msg.names.size();
  const auto fits = [n](std::size_t values) { return values == 0 || values == n; };
  if (n > kCdrJointCapacity || !fits(msg.position.size()) || !fits(msg.velocity.size()) ||
      !fits(msg.effort.size())) {
    return Status::kInvalidArgument;
  }
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_u32(static_cast<std::uint32_t>(n));
  for (const char* name : msg.names) w.put_cstring(name, kCdrJointNameCapacity);
  w.put_f64_sequence(msg.position);
  w.put_f64_sequence(msg.velocity);
  w.put_f64_sequence(msg.effort);
  return w.finish();
}

namespace {

bool valid_node_name(const char* node) {
  return node != nullptr && node[0] != '\0' &&
         bounded_length(node, kCdrNodeNameCapacity) <= kCdrNodeNameCapacity;
}

bool valid_view_features(const HybridlocViewFeatures& msg) {
  const std::size_t n = msg.u_px.size();
  return valid_node_name(msg.node) && n <= kCdrViewFeaturesCapacity && msg.descriptor_dim >= 1 &&
         msg.descriptor_dim <= kCdrDescriptorDimCapacity && msg.v_px.size() == n &&
         msg.strength.size() == n && msg.points_m.size() == 3 * n &&
         msg.descriptors.size() == n * msg.descriptor_dim;
}

}  // namespace

Result<std::size_t> encode_view_features(const HybridlocViewFeatures& msg, Span<std::uint8_t> out) {
  if (!valid_view_features(msg)) return Status::kInvalidArgument;
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_cstring(msg.node, kCdrNodeNameCapacity);
  w.put_u32(msg.station);
  w.put_u32(msg.view);
  w.put_f64(msg.pan_rad);
  w.put_f64(msg.tilt_rad);
  w.put_u32(msg.descriptor_dim);
  w.put_f32_sequence(msg.u_px);
  w.put_f32_sequence(msg.v_px);
  w.put_f32_sequence(msg.strength);
  w.put_u32(static_cast<std::uint32_t>(msg.u_px.size()));  // geometry_msgs/Point[]: x, y, z each
  w.put_f64_array(msg.points_m);
  w.put_f32_sequence(msg.descriptors);
  return w.finish();
}

Result<std::size_t> encode_node_mark(const HybridlocNodeMark& msg, Span<std::uint8_t> out) {
  if (!valid_node_name(msg.node)) return Status::kInvalidArgument;
  CdrWriter w(out);
  put_header(w, msg.header);
  w.put_cstring(msg.node, kCdrNodeNameCapacity);
  w.put_u32(msg.station);
  w.put_u32(msg.views);
  return w.finish();
}

Status scan_points_to_ranges(Span<const MergedPoint> points, Span<float> ranges_m) {
  if (ranges_m.size() != kScanBins) return Status::kInvalidArgument;
  const float inf = std::numeric_limits<float>::infinity();
  for (float& r : ranges_m) r = inf;
  for (const MergedPoint& p : points) {
    if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm)) return Status::kNonFiniteInput;
  }
  for (const MergedPoint& p : points) {
    const double x = p.x_mm;
    const double y = p.y_mm;
    if (x == 0.0 && y == 0.0) continue;
    const double bearing = std::atan2(y, x);  // [-pi, pi]
    std::size_t bin =
        static_cast<std::size_t>(std::lround((bearing - kScanAngleMinRad) / kScanAngleIncrementRad));
    if (bin >= kScanBins) bin -= kScanBins;  // +pi is -pi
    const float range = static_cast<float>(std::sqrt(x * x + y * y) / 1000.0);
    if (range < ranges_m[bin]) ranges_m[bin] = range;
  }
  return Status::kOk;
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

#define HL_ROS2_POINT_MSG      \
  "MSG: geometry_msgs/Point\n" \
  "float64 x\n"                \
  "float64 y\n"                \
  "float64 z\n"

const char kRos2ImageSchemaName[] = "sensor_msgs/msg/Image";
const char kRos2ImageSchema[] =
    "std_msgs/Header header\n"
    "\n"
    "uint32 height\n"
    "uint32 width\n"
    "\n"
    "string encoding\n"
    "\n"
    "uint8 is_bigendian\n"
    "uint32 step\n"
    "uint8[] data\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG;

const char kRos2CameraInfoSchemaName[] = "sensor_msgs/msg/CameraInfo";
const char kRos2CameraInfoSchema[] =
    "std_msgs/Header header\n"
    "\n"
    "uint32 height\n"
    "uint32 width\n"
    "\n"
    "string distortion_model\n"
    "\n"
    "float64[] d\n"
    "\n"
    "float64[9] k\n"
    "\n"
    "float64[9] r\n"
    "\n"
    "float64[12] p\n"
    "\n"
    "uint32 binning_x\n"
    "uint32 binning_y\n"
    "\n"
    "RegionOfInterest roi\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG "\n" HL_ROS2_SEPARATOR
    "MSG: sensor_msgs/RegionOfInterest\n"
    "uint32 x_offset\n"
    "uint32 y_offset\n"
    "\n"
    "uint32 height\n"
    "uint32 width\n"
    "\n"
    "bool do_rectify\n";

const char kRos2JointStateSchemaName[] = "sensor_msgs/msg/JointState";
const char kRos2JointStateSchema[] =
    "std_msgs/Header header\n"
    "\n"
    "string[] name\n"
    "float64[] position\n"
    "float64[] velocity\n"
    "float64[] effort\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG;

// hybridloc's own messages: their .msg text as in docs/recording-format.md.
const char kHybridlocViewFeaturesSchemaName[] = "hybridloc_msgs/msg/ViewFeatures";
const char kHybridlocViewFeaturesSchema[] =
    "# hybridloc_msgs/msg/ViewFeatures: the features of one camera view of a node point or station.\n"
    "std_msgs/Header header      # stamp: capture; frame_id: base_link (the points are in the robot frame)\n"
    "string node                 # node name, 1-15 bytes\n"
    "uint32 station              # 0: the node point; k >= 1: the k-th station of that node\n"
    "uint32 view                 # index of this view in its sweep (0 .. views-1)\n"
    "float64 pan_rad             # the pan/tilt angles the mount reached\n"
    "float64 tilt_rad\n"
    "uint32 descriptor_dim       # 36 (PCA-SIFT)\n"
    "float32[] u_px              # keypoint column in the rectified left image, one per feature\n"
    "float32[] v_px              # keypoint row\n"
    "float32[] strength          # detector response\n"
    "geometry_msgs/Point[] points  # 3D position in base_link, m\n"
    "float32[] descriptors       # descriptor_dim values per feature, feature after feature\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG
    "\n" HL_ROS2_SEPARATOR HL_ROS2_POINT_MSG;

const char kHybridlocNodeMarkSchemaName[] = "hybridloc_msgs/msg/NodeMark";
const char kHybridlocNodeMarkSchema[] =
    "# hybridloc_msgs/msg/NodeMark: a node point (or a station of a node) recorded completely.\n"
    "std_msgs/Header header      # stamp: the stamp of the /scan taken standing there; frame_id: base_link\n"
    "string node                 # node name, 1-15 bytes; the first mark of a name is its node point\n"
    "uint32 station              # 0: the node point; k >= 1: its k-th station\n"
    "uint32 views                # views taken there (the ViewFeatures with this node and station)\n"
    "\n" HL_ROS2_SEPARATOR HL_ROS2_HEADER_MSG "\n" HL_ROS2_SEPARATOR HL_ROS2_TIME_MSG;

#undef HL_ROS2_POINT_MSG
#undef HL_ROS2_SEPARATOR
#undef HL_ROS2_TIME_MSG
#undef HL_ROS2_HEADER_MSG

}  // namespace hybridloc::hal
