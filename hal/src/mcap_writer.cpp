#include "hybridloc/hal/mcap_writer.h"

#include "hybridloc/base/crc32.h"

#include <cstring>

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal {
namespace {

constexpr std::uint64_t kStringPrefixSize = 4;
constexpr std::uint64_t kStatisticsFixedSize = 8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4;
constexpr std::uint64_t kChannelCountEntrySize = 2 + 8;
constexpr std::uint64_t kSummaryOffsetSize = 1 + 8 + 8;
constexpr std::uint64_t kFooterSize = 8 + 8 + 4;
constexpr std::uint64_t kDataEndSize = 4;
constexpr std::uint64_t kMessageFixedSize = 2 + 4 + 8 + 8;

// Length of a zero-terminated string, or kMcapStringLengthCapacity + 1 when longer (or null).
std::size_t bounded_length(const char* s) {
  if (s == nullptr) return kMcapStringLengthCapacity + 1;
  std::size_t n = 0;
  while (n <= kMcapStringLengthCapacity && s[n] != '\0') ++n;
  return n;
}

bool valid_string(const char* s) {
  return bounded_length(s) <= kMcapStringLengthCapacity;
}

}  // namespace

Status MemoryByteSink::write(Span<const std::uint8_t> bytes) {
  if (bytes.size() > buffer_.size() - size_) return Status::kBufferTooSmall;
  if (!bytes.empty()) std::memcpy(buffer_.data() + size_, bytes.data(), bytes.size());
  size_ += bytes.size();
  return Status::kOk;
}

Status McapWriter::emit(Span<const std::uint8_t> bytes) {
  if (state_ == McapWriterState::kFailed) return Status::kIoError;
  if (bytes.empty()) return Status::kOk;
  const Status s = sink_.write(bytes);
  if (!ok(s)) {
    state_ = McapWriterState::kFailed;
    return s;
  }
  if (in_data_section_) data_crc_ = crc32_ieee_update(data_crc_, bytes);
  if (in_summary_) summary_crc_ = crc32_ieee_update(summary_crc_, bytes);
  offset_ += bytes.size();
  return Status::kOk;
}

Status McapWriter::emit_record_header(McapOpcode opcode, std::uint64_t length) {
  std::uint8_t b[kMcapRecordHeaderSize];
  b[0] = static_cast<std::uint8_t>(opcode);
  put_u32_le(b + 1, static_cast<std::uint32_t>(length));
  put_u32_le(b + 5, static_cast<std::uint32_t>(length >> 32));
  return emit(Span<const std::uint8_t>(b, sizeof(b)));
}

Status McapWriter::emit_u16(std::uint16_t v) {
  std::uint8_t b[2];
  put_u16_le(b, v);
  return emit(Span<const std::uint8_t>(b, sizeof(b)));
}

Status McapWriter::emit_u32(std::uint32_t v) {
  std::uint8_t b[4];
  put_u32_le(b, v);
  return emit(Span<const std::uint8_t>(b, sizeof(b)));
}

Status McapWriter::emit_u64(std::uint64_t v) {
  std::uint8_t b[8];
  put_u32_le(b, static_cast<std::uint32_t>(v));
  put_u32_le(b + 4, static_cast<std::uint32_t>(v >> 32));
  return emit(Span<const std::uint8_t>(b, sizeof(b)));
}

Status McapWriter::emit_string(const char* s, std::size_t length) {
  HL_TRY(emit_u32(static_cast<std::uint32_t>(length)));
  return emit(Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s), length));
}

Status McapWriter::require_open() const {
  if (state_ == McapWriterState::kFailed) return Status::kIoError;
  if (state_ != McapWriterState::kOpen) return Status::kInvalidArgument;
  return Status::kOk;
}

McapWriter::ChannelEntry* McapWriter::find_channel(std::uint16_t id) {
  for (std::size_t i = 0; i < channel_count_; ++i) {
    if (channels_[i].id == id) return &channels_[i];
  }
  return nullptr;
}

bool McapWriter::has_schema(std::uint16_t id) const {
  for (std::size_t i = 0; i < schema_count_; ++i) {
    if (schema_ids_[i] == id) return true;
  }
  return false;
}

Status McapWriter::open(const char* profile, const char* library) {
  if (state_ != McapWriterState::kIdle) return Status::kInvalidArgument;
  if (!valid_string(profile) || !valid_string(library)) return Status::kInvalidArgument;
  const std::size_t profile_len = bounded_length(profile);
  const std::size_t library_len = bounded_length(library);
  in_data_section_ = true;
  HL_TRY(emit(Span<const std::uint8_t>(kMcapMagic, kMcapMagicSize)));
  HL_TRY(emit_record_header(McapOpcode::kHeader, 2 * kStringPrefixSize + profile_len + library_len));
  HL_TRY(emit_string(profile, profile_len));
  HL_TRY(emit_string(library, library_len));
  state_ = McapWriterState::kOpen;
  return Status::kOk;
}

Status McapWriter::add_schema(std::uint16_t id, const char* name, const char* encoding,
                              Span<const std::uint8_t> data) {
  HL_TRY(require_open());
  if (id == 0 || has_schema(id) || !valid_string(name) || !valid_string(encoding)) {
    return Status::kInvalidArgument;
  }
  if (data.size() > 0xFFFFFFFFu) return Status::kInvalidArgument;
  if (schema_count_ >= kMcapSchemaCapacity) return Status::kCapacityExceeded;
  const std::size_t name_len = bounded_length(name);
  const std::size_t encoding_len = bounded_length(encoding);
  const std::uint64_t length = 2 + 3 * kStringPrefixSize + name_len + encoding_len + data.size();
  HL_TRY(emit_record_header(McapOpcode::kSchema, length));
  HL_TRY(emit_u16(id));
  HL_TRY(emit_string(name, name_len));
  HL_TRY(emit_string(encoding, encoding_len));
  HL_TRY(emit_u32(static_cast<std::uint32_t>(data.size())));
  HL_TRY(emit(data));
  schema_ids_[schema_count_++] = id;
  return Status::kOk;
}

Status McapWriter::add_channel(std::uint16_t id, std::uint16_t schema_id, const char* topic,
                               const char* message_encoding, Span<const McapMetadataEntry> metadata) {
  HL_TRY(require_open());
  if (find_channel(id) != nullptr || (schema_id != 0 && !has_schema(schema_id)))
    return Status::kInvalidArgument;
  if (!valid_string(topic) || !valid_string(message_encoding)) return Status::kInvalidArgument;
  if (metadata.size() > kMcapMetadataCapacity) return Status::kCapacityExceeded;
  if (channel_count_ >= kMcapChannelCapacity) return Status::kCapacityExceeded;
  std::uint64_t metadata_len = 0;
  for (const McapMetadataEntry& e : metadata) {
    if (!valid_string(e.key) || !valid_string(e.value)) return Status::kInvalidArgument;
    metadata_len += 2 * kStringPrefixSize + bounded_length(e.key) + bounded_length(e.value);
  }
  const std::size_t topic_len = bounded_length(topic);
  const std::size_t encoding_len = bounded_length(message_encoding);
  const std::uint64_t length = 2 + 2 + 3 * kStringPrefixSize + topic_len + encoding_len + metadata_len;
  HL_TRY(emit_record_header(McapOpcode::kChannel, length));
  HL_TRY(emit_u16(id));
  HL_TRY(emit_u16(schema_id));
  HL_TRY(emit_string(topic, topic_len));
  HL_TRY(emit_string(message_encoding, encoding_len));
  HL_TRY(emit_u32(static_cast<std::uint32_t>(metadata_len)));
  for (const McapMetadataEntry& e : metadata) {
    HL_TRY(emit_string(e.key, bounded_length(e.key)));
    HL_TRY(emit_string(e.value, bounded_length(e.value)));
  }
  channels_[channel_count_].id = id;
  channels_[channel_count_].message_count = 0;
  ++channel_count_;
  return Status::kOk;
}

Status McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                 std::uint64_t publish_time_ns, Span<const std::uint8_t> data) {
  HL_TRY(require_open());
  ChannelEntry* channel = find_channel(channel_id);
  if (channel == nullptr) return Status::kInvalidArgument;
  HL_TRY(emit_record_header(McapOpcode::kMessage, kMessageFixedSize + data.size()));
  HL_TRY(emit_u16(channel_id));
  HL_TRY(emit_u32(sequence));
  HL_TRY(emit_u64(log_time_ns));
  HL_TRY(emit_u64(publish_time_ns));
  HL_TRY(emit(data));
  if (message_count_ == 0 || log_time_ns < first_log_time_ns_) first_log_time_ns_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > last_log_time_ns_) last_log_time_ns_ = log_time_ns;
  ++message_count_;
  ++channel->message_count;
  return Status::kOk;
}

Status McapWriter::emit_statistics() {
  const std::uint64_t counts_len = channel_count_ * kChannelCountEntrySize;
  HL_TRY(emit_record_header(McapOpcode::kStatistics, kStatisticsFixedSize + counts_len));
  HL_TRY(emit_u64(message_count_));
  HL_TRY(emit_u16(static_cast<std::uint16_t>(schema_count_)));
  HL_TRY(emit_u32(static_cast<std::uint32_t>(channel_count_)));
  HL_TRY(emit_u32(0));  // attachments
  HL_TRY(emit_u32(0));  // metadata records
  HL_TRY(emit_u32(0));  // chunks
  HL_TRY(emit_u64(first_log_time_ns_));
  HL_TRY(emit_u64(last_log_time_ns_));
  HL_TRY(emit_u32(static_cast<std::uint32_t>(counts_len)));
  for (std::size_t i = 0; i < channel_count_; ++i) {
    HL_TRY(emit_u16(channels_[i].id));
    HL_TRY(emit_u64(channels_[i].message_count));
  }
  return Status::kOk;
}

Status McapWriter::close() {
  HL_TRY(require_open());
  in_data_section_ = false;
  HL_TRY(emit_record_header(McapOpcode::kDataEnd, kDataEndSize));
  HL_TRY(emit_u32(data_crc_));
  const std::uint64_t summary_start = offset_;
  in_summary_ = true;
  HL_TRY(emit_statistics());
  const std::uint64_t summary_offset_start = offset_;
  HL_TRY(emit_record_header(McapOpcode::kSummaryOffset, kSummaryOffsetSize));
  const std::uint8_t group_opcode[1] = {static_cast<std::uint8_t>(McapOpcode::kStatistics)};
  HL_TRY(emit(Span<const std::uint8_t>(group_opcode, 1)));
  HL_TRY(emit_u64(summary_start));
  HL_TRY(emit_u64(summary_offset_start - summary_start));
  HL_TRY(emit_record_header(McapOpcode::kFooter, kFooterSize));
  HL_TRY(emit_u64(summary_start));
  HL_TRY(emit_u64(summary_offset_start));
  in_summary_ = false;
  HL_TRY(emit_u32(summary_crc_));
  HL_TRY(emit(Span<const std::uint8_t>(kMcapMagic, kMcapMagicSize)));
  state_ = McapWriterState::kClosed;
  return Status::kOk;
}

}  // namespace hybridloc::hal
