#include "hybridloc/hal/ros2_cdr_reader.h"

#include <cmath>

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal {
namespace {

constexpr std::size_t kEncapsulationSize = 4;
constexpr std::size_t kCovarianceValues = 36;

std::uint64_t load_u64_le(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(get_u32_le(p)) | (static_cast<std::uint64_t>(get_u32_le(p + 4)) << 32);
}

void get_header(CdrReader& r, CdrHeader* h) {
  h->sec = r.get_i32();
  h->nanosec = r.get_u32();
  h->frame_id = r.get_string();
}

// A float32[] sequence in place.
CdrF32Array get_f32_seq(CdrReader& r) {
  const std::uint32_t n = r.get_count(4, 4);
  const std::uint8_t* p = r.cursor();
  r.get_bytes(std::size_t{n} * 4);
  return ok(r.status()) ? CdrF32Array(p, n) : CdrF32Array();
}

CdrF64Array get_f64_seq(CdrReader& r, std::size_t values_per_element) {
  const std::uint32_t n = r.get_count(8 * values_per_element, 8);
  const std::uint8_t* p = r.cursor();
  r.get_bytes(std::size_t{n} * 8 * values_per_element);
  return ok(r.status()) ? CdrF64Array(p, std::size_t{n} * values_per_element) : CdrF64Array();
}

void get_f64_array(CdrReader& r, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = r.get_f64();
}

}  // namespace

CdrReader::CdrReader(Span<const std::uint8_t> bytes) : bytes_(bytes) {
  if (bytes_.size() < kEncapsulationSize) {
    status_ = Status::kParseError;
    return;
  }
  // 00 01: CDR little-endian (the options bytes that follow are ignored, as ROS 2 does).
  if (bytes_[0] != 0x00 || bytes_[1] != 0x01) {
    status_ = Status::kProtocolError;
    return;
  }
  pos_ = kEncapsulationSize;
}

void CdrReader::fail(Status s) {
  if (ok(status_)) status_ = s;
}

bool CdrReader::take(std::size_t n) {
  if (!ok(status_)) return false;
  if (n > bytes_.size() - pos_) {
    status_ = Status::kParseError;
    return false;
  }
  return true;
}

void CdrReader::align(std::size_t n) {
  if (!ok(status_)) return;
  const std::size_t body = pos_ - kEncapsulationSize;
  const std::size_t pad = (n - body % n) % n;
  if (pad > bytes_.size() - pos_) {
    pos_ = bytes_.size();  // padding at the very end may be absent; the next field fails
    return;
  }
  pos_ += pad;
}

std::uint8_t CdrReader::get_u8() {
  if (!take(1)) return 0;
  return bytes_[pos_++];
}

std::uint16_t CdrReader::get_u16() {
  align(2);
  if (!take(2)) return 0;
  const std::uint16_t v = get_u16_le(bytes_.data() + pos_);
  pos_ += 2;
  return v;
}

std::uint32_t CdrReader::get_u32() {
  align(4);
  if (!take(4)) return 0;
  const std::uint32_t v = get_u32_le(bytes_.data() + pos_);
  pos_ += 4;
  return v;
}

std::int32_t CdrReader::get_i32() {
  return static_cast<std::int32_t>(get_u32());
}

float CdrReader::get_f32() {
  const std::uint32_t bits = get_u32();
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof(v));
  return v;
}

double CdrReader::get_f64() {
  align(8);
  if (!take(8)) return 0.0;
  const std::uint64_t bits = load_u64_le(bytes_.data() + pos_);
  pos_ += 8;
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof(v));
  return v;
}

Span<const char> CdrReader::get_string() {
  const std::uint32_t length = get_u32();
  if (!ok(status_)) return {};
  if (length == 0) {  // some writers give an empty string as length 0, no bytes
    return Span<const char>("", 0);
  }
  if (!take(length)) return {};
  const char* s = reinterpret_cast<const char*>(bytes_.data() + pos_);
  if (s[length - 1] != '\0') {
    status_ = Status::kProtocolError;
    return {};
  }
  pos_ += length;
  return Span<const char>(s, length - 1);
}

std::uint32_t CdrReader::get_count(std::size_t element_size, std::size_t alignment) {
  const std::uint32_t n = get_u32();
  if (!ok(status_)) return 0;
  if (n > 0) align(alignment);
  if (element_size > 0 && n > (bytes_.size() - pos_) / element_size) {
    status_ = Status::kParseError;
    return 0;
  }
  return n;
}

Span<const std::uint8_t> CdrReader::get_bytes(std::size_t n) {
  if (!take(n)) return {};
  const Span<const std::uint8_t> out(bytes_.data() + pos_, n);
  pos_ += n;
  return out;
}

float CdrF32Array::operator[](std::size_t i) const {
  const std::uint32_t bits = get_u32_le(bytes_ + 4 * i);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof(v));
  return v;
}

std::size_t CdrF32Array::copy_to(Span<float> out) const {
  const std::size_t n = count_ < out.size() ? count_ : out.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = (*this)[i];
  return n;
}

double CdrF64Array::operator[](std::size_t i) const {
  const std::uint64_t bits = load_u64_le(bytes_ + 8 * i);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof(v));
  return v;
}

std::size_t CdrF64Array::copy_to(Span<double> out) const {
  const std::size_t n = count_ < out.size() ? count_ : out.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = (*this)[i];
  return n;
}

std::uint64_t CdrHeader::stamp_ns() const {
  if (sec < 0) return 0;
  return static_cast<std::uint64_t>(sec) * 1000000000ull + nanosec;
}

double CdrOdometryPose::yaw_rad() const {
  const double x = orientation_xyzw[0], y = orientation_xyzw[1], z = orientation_xyzw[2],
               w = orientation_xyzw[3];
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

bool CdrJointState::position_of(const char* name, double* out) const {
  for (std::size_t i = 0; i < joints && i < position.size(); ++i) {
    if (cdr_string_equals(names[i], name)) {
      *out = position[i];
      return true;
    }
  }
  return false;
}

bool cdr_string_equals(Span<const char> s, const char* text) {
  std::size_t i = 0;
  for (; i < s.size(); ++i) {
    if (text[i] == '\0' || text[i] != s[i]) return false;
  }
  return text[i] == '\0';
}

Status decode_laser_scan(Span<const std::uint8_t> bytes, CdrLaserScan* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->angle_min_rad = r.get_f32();
  out->angle_max_rad = r.get_f32();
  out->angle_increment_rad = r.get_f32();
  out->time_increment_s = r.get_f32();
  out->scan_time_s = r.get_f32();
  out->range_min_m = r.get_f32();
  out->range_max_m = r.get_f32();
  out->ranges_m = get_f32_seq(r);
  out->intensities = get_f32_seq(r);
  return r.status();
}

Status decode_odometry_pose(Span<const std::uint8_t> bytes, CdrOdometryPose* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->child_frame_id = r.get_string();
  get_f64_array(r, out->position_m, 3);
  get_f64_array(r, out->orientation_xyzw, 4);
  double covariance[kCovarianceValues] = {};
  get_f64_array(r, covariance, kCovarianceValues);
  out->covariance0 = covariance[0];
  get_f64_array(r, covariance, 6);  // the twist
  get_f64_array(r, covariance, kCovarianceValues);
  return r.status();
}

Status decode_joint_state(Span<const std::uint8_t> bytes, CdrJointState* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  const std::uint32_t n = r.get_count(5, 4);  // a string is at least u32 length + zero
  if (n > kCdrReaderJointCapacity) return ok(r.status()) ? Status::kCapacityExceeded : r.status();
  out->joints = n;
  for (std::uint32_t i = 0; i < n; ++i) out->names[i] = r.get_string();
  out->position = get_f64_seq(r, 1);
  out->velocity = get_f64_seq(r, 1);
  out->effort = get_f64_seq(r, 1);
  if (!ok(r.status())) return r.status();
  const bool sizes_ok = (out->position.empty() || out->position.size() == n) &&
                        (out->velocity.empty() || out->velocity.size() == n) &&
                        (out->effort.empty() || out->effort.size() == n);
  return sizes_ok ? Status::kOk : Status::kProtocolError;
}

Status decode_image(Span<const std::uint8_t> bytes, CdrImage* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->height = r.get_u32();
  out->width = r.get_u32();
  out->encoding = r.get_string();
  out->is_bigendian = r.get_u8();
  out->step = r.get_u32();
  const std::uint32_t n = r.get_count(1, 1);
  out->data = r.get_bytes(n);
  if (!ok(r.status())) return r.status();
  return std::uint64_t{out->height} * out->step == n ? Status::kOk : Status::kProtocolError;
}

Status decode_camera_info(Span<const std::uint8_t> bytes, CdrCameraInfo* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->height = r.get_u32();
  out->width = r.get_u32();
  out->distortion_model = r.get_string();
  out->d = get_f64_seq(r, 1);
  get_f64_array(r, out->k, 9);
  get_f64_array(r, out->r, 9);
  get_f64_array(r, out->p, 12);
  out->binning_x = r.get_u32();
  out->binning_y = r.get_u32();
  out->roi_x_offset = r.get_u32();
  out->roi_y_offset = r.get_u32();
  out->roi_height = r.get_u32();
  out->roi_width = r.get_u32();
  out->roi_do_rectify = r.get_u8() != 0;
  return r.status();
}

Status decode_view_features(Span<const std::uint8_t> bytes, CdrViewFeatures* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->node = r.get_string();
  out->station = r.get_u32();
  out->view = r.get_u32();
  out->pan_rad = r.get_f64();
  out->tilt_rad = r.get_f64();
  out->descriptor_dim = r.get_u32();
  out->u_px = get_f32_seq(r);
  out->v_px = get_f32_seq(r);
  out->strength = get_f32_seq(r);
  out->points_m = get_f64_seq(r, 3);
  out->descriptors = get_f32_seq(r);
  if (!ok(r.status())) return r.status();
  const std::size_t n = out->u_px.size();
  out->features = n;
  const bool sizes_ok = out->v_px.size() == n && out->strength.size() == n && out->points_m.size() == 3 * n &&
                        out->descriptors.size() == n * std::size_t{out->descriptor_dim};
  return sizes_ok ? Status::kOk : Status::kProtocolError;
}

Status decode_node_mark(Span<const std::uint8_t> bytes, CdrNodeMark* out) {
  CdrReader r(bytes);
  get_header(r, &out->header);
  out->node = r.get_string();
  out->station = r.get_u32();
  out->views = r.get_u32();
  return r.status();
}

}  // namespace hybridloc::hal
