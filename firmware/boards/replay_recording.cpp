#include "replay_recording.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>

namespace hybridloc::firmware {
namespace {

constexpr const char* kScanTopic = "/scan";
constexpr const char* kJointsTopic = "/pan_tilt/joint_states";
constexpr const char* kFeaturesTopic = "/hybridloc/features";
constexpr const char* kNodeTopic = "/hybridloc/node";

// A node name that fits (1 .. kReplayNodeNameCapacity - 1 bytes) copied into dst.
bool copy_name(Span<const char> name, char (&dst)[kReplayNodeNameCapacity]) {
  if (name.empty() || name.size() >= kReplayNodeNameCapacity) return false;
  std::memcpy(dst, name.data(), name.size());
  dst[name.size()] = '\0';
  return true;
}

}  // namespace

Status ReplayRecording::index(hal::ByteSource& source) {
  source_ = &source;
  marks_.clear();
  views_.clear();
  counters_ = ReplayIndexCounters();
  truncated_ = false;
  reason_[0] = '\0';
  recent_count_ = 0;
  joints_fresh_ = false;
  pending_ = false;
  pending_has_scan_ = false;
  hal::McapReaderOptions options;
  options.check_crcs = false;  // a replay reads what is there; the map builder checks the CRCs
  hal::McapReader* reader = new (reader_storage_) hal::McapReader(source, options);  // no heap
  if (reader->open() != Status::kOk) {
    std::snprintf(reason_, sizeof reason_, "not a readable MCAP file: %.200s", reader->end_reason());
    return reader->end() == hal::McapReadEnd::kIoError ? Status::kIoError : Status::kParseError;
  }
  hal::McapRecord r;
  while (reader->next(&r)) {
    if (r.opcode == static_cast<std::uint8_t>(hal::McapOpcode::kMessage) && !r.in_summary) on_message(r);
  }
  return finish(*reader);
}

Status ReplayRecording::finish(const hal::McapReader& reader) {
  if (pending_) ++counters_.sweeps_without_mark;
  drop_pending();
  const hal::McapReadEnd end = reader.end();
  if (end != hal::McapReadEnd::kComplete && end != hal::McapReadEnd::kTruncated) {
    std::snprintf(reason_, sizeof reason_, "MCAP file refused after %zu marks: %.180s", marks_.size(),
                  reader.end_reason());
    return end == hal::McapReadEnd::kIoError ? Status::kIoError : Status::kParseError;
  }
  truncated_ = end == hal::McapReadEnd::kTruncated;
  if (marks_.empty()) {
    std::snprintf(reason_, sizeof reason_, "no node mark (%s) in the recording (%llu messages%s%.160s)",
                  kNodeTopic, static_cast<unsigned long long>(counters_.messages), truncated_ ? "; " : "",
                  truncated_ ? reader.end_reason() : "");
    return Status::kParseError;
  }
  if (counters_.marks_dropped > 0 || counters_.views_dropped > 0) {
    std::snprintf(reason_, sizeof reason_,
                  "the recording holds more than the replay keeps: %u marks dropped (capacity %zu), %u views "
                  "dropped (capacity %zu)",
                  counters_.marks_dropped, kReplayMarkCapacity, counters_.views_dropped, kReplayViewCapacity);
    return Status::kCapacityExceeded;
  }
  if (truncated_) std::snprintf(reason_, sizeof reason_, "%.200s", reader.end_reason());
  return Status::kOk;
}

Status ReplayRecording::read_message(std::uint64_t offset, std::uint64_t size,
                                     Span<const std::uint8_t>* bytes) {
  if (size > sizeof message_) return Status::kBufferTooSmall;
  const std::size_t n = static_cast<std::size_t>(size);
  const Result<std::size_t> got = source_->read_at(offset, Span<std::uint8_t>(message_, n));
  if (!got.ok()) return got.status();
  if (got.value() != n) return Status::kOutOfRange;
  *bytes = Span<const std::uint8_t>(message_, n);
  return Status::kOk;
}

void ReplayRecording::on_message(const hal::McapRecord& r) {
  ++counters_.messages;
  if (r.channel == nullptr) return;
  const char* topic = r.channel->topic;
  if (std::strcmp(topic, kScanTopic) == 0) {
    on_scan(r.message);
  } else if (std::strcmp(topic, kFeaturesTopic) == 0) {
    on_features(r.message);
  } else if (std::strcmp(topic, kNodeTopic) == 0) {
    on_node(r.message);
  } else if (std::strcmp(topic, kJointsTopic) == 0) {
    Span<const std::uint8_t> bytes;
    hal::CdrJointState js;
    joints_fresh_ = read_message(r.message.data_offset, r.message.data_size, &bytes) == Status::kOk &&
                    hal::decode_joint_state(bytes, &js) == Status::kOk &&
                    js.position_of("pan", &joint_pan_rad_) && js.position_of("tilt", &joint_tilt_rad_);
    if (!joints_fresh_) ++counters_.messages_refused;
    joints_offset_ = r.message.data_offset;
    joints_size_ = static_cast<std::uint32_t>(r.message.data_size);
  }
}

void ReplayRecording::on_scan(const hal::McapMessageInfo& m) {
  Span<const std::uint8_t> bytes;
  hal::CdrLaserScan scan;
  if (read_message(m.data_offset, m.data_size, &bytes) != Status::kOk ||
      hal::decode_laser_scan(bytes, &scan) != Status::kOk) {
    ++counters_.messages_refused;
    return;
  }
  RecentScan& slot = recent_[recent_count_ % kReplayRecentScans];
  slot.stamp_ns = scan.header.stamp_ns();
  slot.offset = m.data_offset;
  slot.size = static_cast<std::uint32_t>(m.data_size);
  ++recent_count_;
}

void ReplayRecording::drop_pending() {
  if (pending_) (void)views_.resize_down(pending_first_);
  pending_ = false;
  pending_has_scan_ = false;
}

void ReplayRecording::on_features(const hal::McapMessageInfo& m) {
  Span<const std::uint8_t> bytes;
  hal::CdrViewFeatures vf;
  char node[kReplayNodeNameCapacity];
  if (read_message(m.data_offset, m.data_size, &bytes) != Status::kOk ||
      hal::decode_view_features(bytes, &vf) != Status::kOk || !copy_name(vf.node, node)) {
    ++counters_.messages_refused;
    return;
  }
  // Another node or station, or a sweep that starts again: the views so far never got their mark.
  if (pending_ && (std::strcmp(node, pending_node_) != 0 || vf.station != pending_station_ ||
                   (views_.size() > pending_first_ && vf.view <= views_.back().view))) {
    ++counters_.sweeps_without_mark;
    drop_pending();
  }
  if (!pending_) {
    pending_ = true;
    std::memcpy(pending_node_, node, sizeof node);
    pending_station_ = vf.station;
    pending_first_ = static_cast<std::uint32_t>(views_.size());
    pending_has_scan_ = recent_count_ > 0;
    if (pending_has_scan_) pending_scan_ = recent_[(recent_count_ - 1) % kReplayRecentScans];
  }
  ReplayView v;
  v.view = vf.view;
  v.pan_rad = joints_fresh_ ? joint_pan_rad_ : vf.pan_rad;
  v.tilt_rad = joints_fresh_ ? joint_tilt_rad_ : vf.tilt_rad;
  v.features_offset = m.data_offset;
  v.features_size = static_cast<std::uint32_t>(m.data_size);
  v.joints_offset = joints_fresh_ ? joints_offset_ : 0;
  v.joints_size = joints_fresh_ ? joints_size_ : 0;
  joints_fresh_ = false;
  if (views_.push_back(v) != Status::kOk) ++counters_.views_dropped;
}

bool ReplayRecording::find_scan(std::uint64_t stamp_ns, RecentScan* out) const {
  const std::size_t kept = recent_count_ < kReplayRecentScans ? recent_count_ : kReplayRecentScans;
  for (std::size_t i = 0; i < kept; ++i) {
    const RecentScan& s = recent_[(recent_count_ - 1 - i) % kReplayRecentScans];
    if (s.stamp_ns == stamp_ns) {
      *out = s;
      return true;
    }
  }
  return false;
}

void ReplayRecording::on_node(const hal::McapMessageInfo& m) {
  Span<const std::uint8_t> bytes;
  hal::CdrNodeMark nm;
  ReplayMarkEntry e;
  if (read_message(m.data_offset, m.data_size, &bytes) != Status::kOk ||
      hal::decode_node_mark(bytes, &nm) != Status::kOk || !copy_name(nm.node, e.node)) {
    ++counters_.messages_refused;
    drop_pending();
    return;
  }
  e.station = nm.station;
  e.stamp_ns = nm.header.stamp_ns();
  const bool ours = pending_ && std::strcmp(pending_node_, e.node) == 0 && pending_station_ == e.station;
  if (pending_ && !ours) ++counters_.sweeps_without_mark;
  RecentScan scan;
  bool has_scan = find_scan(e.stamp_ns, &scan);
  if (!has_scan && ours && pending_has_scan_) {
    scan = pending_scan_;
    has_scan = true;
  }
  if (!has_scan && !ours && recent_count_ > 0) {  // a mark without views: the last scan
    scan = recent_[(recent_count_ - 1) % kReplayRecentScans];
    has_scan = true;
  }
  if (!has_scan) {
    ++counters_.marks_without_scan;
    drop_pending();
    return;
  }
  e.scan_offset = scan.offset;
  e.scan_size = scan.size;
  e.first_view = ours ? pending_first_ : static_cast<std::uint32_t>(views_.size());
  e.views = ours ? static_cast<std::uint32_t>(views_.size()) - pending_first_ : 0;
  if (!ours) drop_pending();
  pending_ = false;  // the sweep's views stay: they are the mark's
  pending_has_scan_ = false;
  if (marks_.push_back(e) != Status::kOk) {
    ++counters_.marks_dropped;
    (void)views_.resize_down(e.first_view);
  }
}

const ReplayMarkEntry* ReplayRecording::find(const char* node, std::uint32_t station,
                                             std::uint32_t* stations) const {
  const ReplayMarkEntry* found = nullptr;
  std::uint32_t n = 0;
  for (const ReplayMarkEntry& m : marks_) {
    if (std::strcmp(m.node, node) != 0) continue;
    ++n;
    if (m.station == station && found == nullptr) found = &m;
  }
  if (stations != nullptr) *stations = n;
  return found;
}

Span<const ReplayView> ReplayRecording::views(const ReplayMarkEntry& m) const {
  return Span<const ReplayView>(views_.data() + m.first_view, m.views);
}

Status ReplayRecording::read_scan(const ReplayMarkEntry& m, hal::CdrLaserScan* scan) {
  Span<const std::uint8_t> bytes;
  HL_TRY(read_message(m.scan_offset, m.scan_size, &bytes));
  return hal::decode_laser_scan(bytes, scan);
}

Status ReplayRecording::read_features(const ReplayView& v, VectorRef<algo::Feature>& out) {
  Span<const std::uint8_t> bytes;
  hal::CdrViewFeatures vf;
  HL_TRY(read_message(v.features_offset, v.features_size, &bytes));
  HL_TRY(hal::decode_view_features(bytes, &vf));
  if (vf.features > 0 && vf.descriptor_dim != algo::kDescriptorDim) return Status::kProtocolError;
  Status s = Status::kOk;
  for (std::size_t i = 0; i < vf.features; ++i) {
    algo::Feature f;
    for (std::size_t d = 0; d < algo::kDescriptorDim; ++d)
      f.descriptor.v[d] = vf.descriptors[i * algo::kDescriptorDim + d];
    f.position_mm.x_mm = static_cast<float>(vf.points_m[3 * i] * 1000.0);
    f.position_mm.y_mm = static_cast<float>(vf.points_m[3 * i + 1] * 1000.0);
    f.position_mm.z_mm = static_cast<float>(vf.points_m[3 * i + 2] * 1000.0);
    if (!std::isfinite(f.position_mm.x_mm) || !std::isfinite(f.position_mm.y_mm) ||
        !std::isfinite(f.position_mm.z_mm)) {
      continue;
    }
    if (out.push_back(f) != Status::kOk) s = Status::kCapacityExceeded;
  }
  return s;
}

}  // namespace hybridloc::firmware
