// parse_mcap (mcap_recording_parse.h): hal::McapReader over a hal::FileByteSource, each message decoded
// by its topic's role.
#include "mcap_recording_parse.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <utility>

#include "hybridloc/hal/file_byte_source.h"
#include "hybridloc/hal/mcap_reader.h"
#include "hybridloc/hal/ros2_cdr_reader.h"
#include "mcap_decompress.h"

namespace hybridloc::mapping::detail {
namespace {

enum class Role {
  kNone,
  kScan,
  kOdom,
  kLeftImage,
  kRightImage,
  kJoints,
  kLeftInfo,
  kRightInfo,
  kFeatures,
  kNode
};

std::string str(Span<const char> s) {
  return std::string(s.data(), s.size());
}

Role role_of(const McapReadOptions& options, const char* topic, bool odometry) {
  if (options.topics.scan == topic) return Role::kScan;
  if (odometry && options.topics.odom == topic) return Role::kOdom;
  if (options.topics.left_image == topic) return Role::kLeftImage;
  if (!options.eigenspace_path.empty()) {  // the image pairs are wanted
    if (options.topics.right_image == topic) return Role::kRightImage;
    if (options.topics.joints == topic) return Role::kJoints;
    if (options.topics.left_info == topic) return Role::kLeftInfo;
    if (options.topics.right_info == topic) return Role::kRightInfo;
  }
  if (options.topics.features == topic) return Role::kFeatures;
  if (options.topics.node == topic) return Role::kNode;
  return Role::kNone;
}

bool open_source(const std::string& path, hal::FileByteSource* src, std::string* error) {
  const Status s = src->open(path.c_str());
  if (s == Status::kOk) return true;
  if (error != nullptr) {
    *error = path + (s == Status::kDeviceUnavailable ? ": cannot open: " : ": not a regular file: ") +
             std::strerror(src->error_number());
  }
  return false;
}

class Parser {
 public:
  Parser(const McapReadOptions& options, bool points, McapParsed* out)
      : options_(options), points_(points), out_(out) {}

  // One message; false with *error when it does not decode.
  bool message(const hal::McapRecord& rec, Role role, Span<const std::uint8_t> data, std::string* error) {
    Status s = Status::kOk;
    switch (role) {
      case Role::kScan:
        s = scan(data);
        break;
      case Role::kOdom:
        s = odom(data);
        break;
      case Role::kFeatures:
        s = features(data, error);
        break;
      case Role::kNode:
        s = node(data);
        break;
      case Role::kLeftImage:
        left_offset_ = rec.message.data_offset;
        left_size_ = rec.message.data_size;
        left_bytes_.assign(data.begin(), data.end());  // empty unless it came from a decompressed chunk
        image_ref(rec, data, &image_view_.left);
        break;
      case Role::kRightImage:
        image_ref(rec, data, &image_view_.right);
        break;
      case Role::kJoints:
        s = joints(data);
        break;
      case Role::kLeftInfo:
      case Role::kRightInfo:
        s = camera_info(data, role == Role::kRightInfo);
        break;
      case Role::kNone:
        break;
    }
    if (s == Status::kOk) return true;
    if (error != nullptr && error->empty()) {
      *error = std::string(rec.channel->topic) + " message " + std::to_string(rec.channel->messages) +
               " (log time " + std::to_string(rec.message.log_time_ns) + " ns): " + status_message(s);
    }
    return false;
  }

  std::size_t pending_views() const {
    std::size_t n = 0;
    for (const auto& p : pending_) n += p.second.size();
    return n;
  }

 private:
  Status scan(Span<const std::uint8_t> data) {
    hal::CdrLaserScan s;
    HL_TRY(hal::decode_laser_scan(data, &s));
    McapScan scan;
    scan.stamp_ns = s.header.stamp_ns();
    if (points_) {
      scan.points_mm.reserve(s.ranges_m.size());
      for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
        const double r = s.ranges_m[i];
        if (!std::isfinite(r) || r < s.range_min_m || r > s.range_max_m || r <= 0.0) continue;
        const double a =
            static_cast<double>(s.angle_min_rad) + static_cast<double>(i) * s.angle_increment_rad;
        scan.points_mm.push_back(algo::Point2{static_cast<float>(r * 1000.0 * std::cos(a)),
                                              static_cast<float>(r * 1000.0 * std::sin(a))});
      }
    }
    out_->scans.push_back(std::move(scan));
    return Status::kOk;
  }

  Status odom(Span<const std::uint8_t> data) {
    hal::CdrOdometryPose o;
    HL_TRY(hal::decode_odometry_pose(data, &o));
    McapOdomPose p;
    p.stamp_ns = o.header.stamp_ns();
    p.pose = algo::Pose2{o.position_m[0] * 1000.0, o.position_m[1] * 1000.0, o.yaw_rad()};
    if (!std::isfinite(p.pose.x_mm) || !std::isfinite(p.pose.y_mm) || !std::isfinite(p.pose.theta_rad)) {
      return Status::kNonFiniteInput;
    }
    if (!out_->odom.empty() && p.stamp_ns < out_->odom.back().stamp_ns)
      return Status::kOk;  // out of order: dropped
    if (!out_->odom.empty() && p.stamp_ns == out_->odom.back().stamp_ns) {
      out_->odom.back() = p;
    } else {
      out_->odom.push_back(p);
    }
    return Status::kOk;
  }

  static void image_ref(const hal::McapRecord& rec, Span<const std::uint8_t> data, McapImageRef* ref) {
    ref->offset = rec.message.data_offset;
    ref->size = rec.message.data_size;
    ref->cdr.assign(data.begin(), data.end());
  }

  // A JointState starts the next image view (the one before is complete).
  Status joints(Span<const std::uint8_t> data) {
    hal::CdrJointState j;
    HL_TRY(hal::decode_joint_state(data, &j));
    end_image_view();
    double pan = 0.0, tilt = 0.0;
    if (!j.position_of("pan", &pan) && j.position.size() > 0) pan = j.position[0];
    if (!j.position_of("tilt", &tilt) && j.position.size() > 1) tilt = j.position[1];
    image_view_.pan_rad = pan;
    image_view_.tilt_rad = tilt;
    return Status::kOk;
  }

  Status camera_info(Span<const std::uint8_t> data, bool right) {
    hal::CdrCameraInfo c;
    HL_TRY(hal::decode_camera_info(data, &c));
    if (right) {
      if (c.p[0] > 0.0) image_view_.baseline_mm = -c.p[3] / c.p[0] * 1000.0;
    } else {
      image_view_.focal_px = c.k[0];
      image_view_.focal_y_px = c.k[4];
      image_view_.cx_px = c.k[2];
      image_view_.cy_px = c.k[5];
    }
    return Status::kOk;
  }

  void end_image_view() {
    if (image_view_.left.size > 0 && image_view_.right.size > 0)
      image_views_.push_back(std::move(image_view_));
    image_view_ = McapImageView();
  }

  Status features(Span<const std::uint8_t> data, std::string* error) {
    hal::CdrViewFeatures v;
    HL_TRY(hal::decode_view_features(data, &v));
    ++out_->feature_messages;
    if (v.descriptor_dim != algo::kDescriptorDim) {
      if (error != nullptr) {
        *error = options_.topics.features + ": descriptor_dim " + std::to_string(v.descriptor_dim) +
                 " (the map's is " + std::to_string(algo::kDescriptorDim) + ")";
      }
      return Status::kInvalidArgument;
    }
    McapView view;
    view.stamp_ns = v.header.stamp_ns();
    view.view = v.view;
    view.pan_rad = v.pan_rad;
    view.tilt_rad = v.tilt_rad;
    view.features.resize(v.features);
    for (std::size_t i = 0; i < v.features; ++i) {
      RecordedFeature& f = view.features[i];
      f.u_px = v.u_px[i];
      f.v_px = v.v_px[i];
      f.strength = v.strength[i];
      f.feature.position_mm = algo::Point3{static_cast<float>(v.points_m[3 * i] * 1000.0),
                                           static_cast<float>(v.points_m[3 * i + 1] * 1000.0),
                                           static_cast<float>(v.points_m[3 * i + 2] * 1000.0)};
      for (std::size_t d = 0; d < algo::kDescriptorDim; ++d) {
        f.feature.descriptor.v[d] = v.descriptors[i * algo::kDescriptorDim + d];
      }
    }
    view.left_image_offset = left_offset_;
    view.left_image_size = left_size_;
    view.left_image_cdr = std::move(left_bytes_);
    left_bytes_.clear();
    left_offset_ = left_size_ = 0;
    pending_[{str(v.node), v.station}].push_back(std::move(view));
    return Status::kOk;
  }

  // The mark confirms the pending views of its node and station; its scan is the /scan of its stamp.
  Status node(Span<const std::uint8_t> data) {
    hal::CdrNodeMark m;
    HL_TRY(hal::decode_node_mark(data, &m));
    const auto key = std::make_pair(str(m.node), m.station);
    McapSweep sweep;
    sweep.node = key.first;
    sweep.station = m.station;
    end_image_view();
    sweep.image_views = std::move(image_views_);
    image_views_.clear();
    auto views = pending_.find(key);
    if (views != pending_.end()) {
      sweep.views = std::move(views->second);
      pending_.erase(views);
    }
    if (out_->scans.empty()) return Status::kOk;  // no scan to stand on: dropped
    std::size_t k = out_->scans.size() - 1;
    for (std::size_t i = out_->scans.size(); i-- > 0;) {
      if (out_->scans[i].stamp_ns == m.header.stamp_ns()) {
        k = i;
        break;
      }
    }
    out_->scans[k].marked = true;
    sweep.scan = k;
    out_->sweeps.push_back(std::move(sweep));
    return Status::kOk;
  }

  const McapReadOptions& options_;
  bool points_;
  McapParsed* out_;
  std::uint64_t left_offset_ = 0, left_size_ = 0;
  std::vector<std::uint8_t> left_bytes_;
  McapImageView image_view_;                // being recorded
  std::vector<McapImageView> image_views_;  // complete, waiting for their mark
  std::map<std::pair<std::string, std::uint32_t>, std::vector<McapView>> pending_;
};

void fill_info(const hal::McapReader& reader, const hal::FileByteSource& src, McapParsed* out) {
  McapRecordingInfo& info = out->info;
  for (const hal::McapChannelEntry& c : reader.channels()) {
    McapTopicInfo t;
    t.name = c.topic;
    const hal::McapSchemaEntry* s = reader.find_schema(c.schema_id);
    t.type = s != nullptr ? s->name : "";
    t.count = c.messages;
    info.topics.push_back(t);
  }
  info.messages = reader.messages_read();
  info.complete = reader.end() == hal::McapReadEnd::kComplete;
  if (!info.complete) info.incomplete_reason = reader.end_reason();
  info.bytes_read = reader.last_complete_offset();
  info.file_bytes = src.size();
  info.profile = reader.profile();
  info.library = reader.library();
  info.compressed_chunks_skipped = reader.chunks_skipped();
  info.compressed_chunks_read = reader.chunks_decompressed();
  std::map<std::string, bool> names;
  for (const McapSweep& s : out->sweeps) {
    names[s.node] = true;
    info.views += s.views.size();
  }
  info.nodes = names.size();
}

}  // namespace

bool parse_mcap(const std::string& path, const McapReadOptions& options, bool points, McapParsed* out,
                std::string* error, bool images) {
  auto src = std::make_unique<hal::FileByteSource>();
  if (!open_source(path, src.get(), error)) return false;
  auto reader = std::make_unique<hal::McapReader>(*src);
  HostChunkDecompressor decompressor;
  reader->set_decompressor(&decompressor);
  const Status opened = reader->open();
  if (reader->end() == hal::McapReadEnd::kNotMcap || reader->end() == hal::McapReadEnd::kIoError) {
    if (error != nullptr) *error = path + ": not readable as MCAP: " + reader->end_reason();
    (void)opened;
    return false;
  }
  Parser parser(options, points, out);
  std::map<std::uint16_t, Role> roles;
  std::vector<std::uint8_t> data;
  hal::McapRecord rec;
  bool first = true;
  while (reader->next(&rec)) {
    if (rec.opcode != static_cast<std::uint8_t>(hal::McapOpcode::kMessage) || rec.channel == nullptr)
      continue;
    if (first || rec.message.log_time_ns < out->info.start_ns) out->info.start_ns = rec.message.log_time_ns;
    if (first || rec.message.log_time_ns > out->info.end_ns) out->info.end_ns = rec.message.log_time_ns;
    first = false;
    auto r = roles.find(rec.channel->id);
    if (r == roles.end())
      r = roles.emplace(rec.channel->id, role_of(options, rec.channel->topic, options.odometry)).first;
    // An image is read later from the file, unless it is in a decompressed chunk (then kept now).
    const bool is_image = r->second == Role::kLeftImage || r->second == Role::kRightImage;
    const bool keep_image =
        is_image && (images || !options.eigenspace_path.empty()) && rec.message.in_decompressed_chunk;
    if (r->second == Role::kNone || (is_image && !keep_image)) {
      (void)parser.message(rec, r->second, Span<const std::uint8_t>(), error);
      continue;
    }
    data.resize(static_cast<std::size_t>(rec.message.data_size));
    const Result<std::size_t> n =
        reader->read_message_data(rec.message, Span<std::uint8_t>(data.data(), data.size()));
    std::string why;
    if (!n.ok() || !parser.message(rec, r->second, Span<const std::uint8_t>(data.data(), n.value()), &why)) {
      if (error != nullptr) *error = path + ": " + (n.ok() ? why : std::string("cannot read a message"));
      return false;
    }
  }
  if (reader->end() == hal::McapReadEnd::kIoError) {
    if (error != nullptr) *error = path + ": " + reader->end_reason();
    return false;
  }
  for (const hal::McapChannelEntry& c : reader->channels()) {
    if (options.topics.scan == c.topic) ++out->scan_channels;
  }
  fill_info(*reader, *src, out);
  return true;
}

bool read_mono8_image(const std::string& path, std::uint64_t offset, std::uint64_t size, int* width,
                      int* height, std::vector<std::uint8_t>* pixels, std::string* error) {
  hal::FileByteSource src;
  if (!open_source(path, &src, error)) return false;
  std::vector<std::uint8_t> data(static_cast<std::size_t>(size));
  const Result<std::size_t> n = src.read_at(offset, Span<std::uint8_t>(data.data(), data.size()));
  if (!n.ok() || n.value() != data.size()) {
    if (error != nullptr) *error = path + ": the view's image: " + status_message(Status::kIoError);
    return false;
  }
  return decode_mono8_image(path, data, width, height, pixels, error);
}

bool decode_mono8_image(const std::string& path, const std::vector<std::uint8_t>& data, int* width,
                        int* height, std::vector<std::uint8_t>* pixels, std::string* error) {
  hal::CdrImage image;
  const Status s = hal::decode_image(Span<const std::uint8_t>(data.data(), data.size()), &image);
  if (s != Status::kOk) {
    if (error != nullptr) *error = path + ": the view's image: " + status_message(s);
    return false;
  }
  if (!hal::cdr_string_equals(image.encoding, "mono8") && !hal::cdr_string_equals(image.encoding, "8UC1")) {
    if (error != nullptr) *error = path + ": the view's image is " + str(image.encoding) + ", not mono8";
    return false;
  }
  if (image.step < image.width || image.width == 0 || image.height == 0) {
    if (error != nullptr)
      *error = path + ": the view's image has step " + std::to_string(image.step) + " for width " +
               std::to_string(image.width);
    return false;
  }
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  pixels->resize(std::size_t{image.width} * image.height);
  for (std::uint32_t row = 0; row < image.height; ++row) {
    std::memcpy(pixels->data() + std::size_t{row} * image.width,
                image.data.data() + std::size_t{row} * image.step, image.width);
  }
  return true;
}

}  // namespace hybridloc::mapping::detail
