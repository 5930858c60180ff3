// Recorder (recorder.h): the file's life (start, stop, failure), the schemas and channels, and the
// writing of one message as one committed record. The messages' contents: recorder_messages.cpp.
#include <cstdio>
#include <cstring>

#include "hybridloc/firmware/recorder.h"

namespace hybridloc::firmware {
namespace {

struct SchemaEntry {
  std::uint16_t id;
  const char* name;
  const char* text;
};

// Schema ids 1..7; the topics below name theirs.
const SchemaEntry kSchemas[] = {
    {1, hal::kRos2LaserScanSchemaName, hal::kRos2LaserScanSchema},
    {2, hal::kRos2OdometrySchemaName, hal::kRos2OdometrySchema},
    {3, hal::kRos2JointStateSchemaName, hal::kRos2JointStateSchema},
    {4, hal::kRos2ImageSchemaName, hal::kRos2ImageSchema},
    {5, hal::kRos2CameraInfoSchemaName, hal::kRos2CameraInfoSchema},
    {6, hal::kHybridlocViewFeaturesSchemaName, hal::kHybridlocViewFeaturesSchema},
    {7, hal::kHybridlocNodeMarkSchemaName, hal::kHybridlocNodeMarkSchema},
};

struct TopicEntry {
  const char* name;
  std::uint16_t schema_id;
  bool image;  // declared only when images are recorded
};

const TopicEntry kTopics[kRecordTopicCount] = {
    {"/scan", 1, false},
    {"/odom", 2, false},
    {"/pan_tilt/joint_states", 3, false},
    {"/stereo/left/image_rect", 4, true},
    {"/stereo/right/image_rect", 4, true},
    {"/stereo/left/camera_info", 5, true},
    {"/stereo/right/camera_info", 5, true},
    {"/hybridloc/features", 6, false},
    {"/hybridloc/node", 7, false},
};

Span<const std::uint8_t> text_bytes(const char* text) {
  return Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text), std::strlen(text));
}

}  // namespace

const char* record_state_name(RecordState s) {
  switch (s) {
    case RecordState::kIdle:
      return "idle";
    case RecordState::kRecording:
      return "recording";
    case RecordState::kFailed:
      return "failed";
    case RecordState::kClosed:
      return "closed";
  }
  return "idle";
}

const char* record_topic_name(RecordTopic t) {
  const std::size_t i = static_cast<std::size_t>(t);
  return i < kRecordTopicCount ? kTopics[i].name : "";
}

void Recorder::attach(RecordFile* file, Span<std::uint8_t> message_buffer) {
  file_ = file;
  message_ = message_buffer;
}

std::uint64_t Recorder::bytes() const {
  if (state_ == RecordState::kFailed && file_ != nullptr) return file_->bytes_durable();
  return writer_ ? writer_->bytes_written() : 0;
}

Status Recorder::start(const char* name, bool with_images) {
  if (state_ == RecordState::kRecording) return Status::kInvalidArgument;
  if (file_ == nullptr) return Status::kDeviceUnavailable;
  std::snprintf(name_, sizeof name_, "%s", name);
  reason_[0] = '\0';
  images_ = with_images;
  messages_ = 0;
  views_ = 0;
  dropped_ = 0;
  node_count_ = 0;
  last_log_ns_ = 0;
  for (std::size_t t = 0; t < kRecordTopicCount; ++t) counts_[t] = sequence_[t] = 0;
  writer_.reset();
  const Status s = file_->open(name);
  if (s != Status::kOk) {
    std::snprintf(reason_, sizeof reason_, "cannot create %s: %s", name, file_->reason());
    state_ = RecordState::kIdle;
    return s;
  }
  writer_.emplace(*file_);
  state_ = RecordState::kRecording;
  return declare();
}

Status Recorder::declare() {
  Status s = writer_->open("ros2", "hybridloc-fw");
  for (const SchemaEntry& e : kSchemas) {
    if (s == Status::kOk) s = writer_->add_schema(e.id, e.name, "ros2msg", text_bytes(e.text));
  }
  for (std::size_t t = 0; t < kRecordTopicCount; ++t) {
    if (kTopics[t].image && !images_) continue;
    if (s == Status::kOk) {
      s = writer_->add_channel(static_cast<std::uint16_t>(t + 1), kTopics[t].schema_id, kTopics[t].name,
                               "cdr");
    }
  }
  if (s == Status::kOk) s = file_->sync();
  return s == Status::kOk ? s : fail(s, "writing the header");
}

Status Recorder::fail(Status s, const char* what) {
  if (state_ != RecordState::kRecording) return s;
  const char* why = file_->reason();
  if (why == nullptr || why[0] == '\0' || std::strcmp(why, "ok") == 0) why = status_message(s);
  std::snprintf(reason_, sizeof reason_, "%s: %s", what, why);
  state_ = RecordState::kFailed;
  (void)file_->close();  // the file ends at its last complete record
  return s;
}

Status Recorder::stop() {
  if (state_ != RecordState::kRecording)
    return state_ == RecordState::kFailed ? Status::kIoError : Status::kOk;
  Status s = writer_->close();
  if (s != Status::kOk) return fail(s, "writing the summary");
  s = file_->sync();
  if (s != Status::kOk) return fail(s, "writing the summary");
  s = file_->close();
  if (s != Status::kOk) return fail(s, "closing the file");
  state_ = RecordState::kClosed;
  return Status::kOk;
}

Status Recorder::write(RecordTopic topic, std::uint64_t stamp_us, Result<std::size_t> encoded) {
  if (state_ != RecordState::kRecording) return Status::kInvalidArgument;
  if (!encoded.ok()) return encoded.status();  // not the file's fault: the caller counts it dropped
  const std::size_t t = static_cast<std::size_t>(topic);
  if (kTopics[t].image && !images_) return Status::kOk;
  std::uint64_t log_ns = stamp_us * 1000u;
  if (log_ns < last_log_ns_) log_ns = last_log_ns_;  // log times never go back
  last_log_ns_ = log_ns;
  Status s = writer_->write_message(static_cast<std::uint16_t>(t + 1), sequence_[t], log_ns, log_ns,
                                    Span<const std::uint8_t>(message_.data(), encoded.value()));
  if (s == Status::kOk) s = file_->commit();
  if (s != Status::kOk) {
    char what[64];
    std::snprintf(what, sizeof what, "writing %s", kTopics[t].name);
    return fail(s, what);
  }
  ++sequence_[t];
  ++counts_[t];
  ++messages_;
  return Status::kOk;
}

Result<std::uint32_t> Recorder::station_of(const char* name) const {
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (std::strcmp(node_names_[i], name) == 0) return node_stations_[i];
  }
  if (node_count_ >= kRecordMaxNodes) return Status::kCapacityExceeded;
  return std::uint32_t{0};
}

}  // namespace hybridloc::firmware
