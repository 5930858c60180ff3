// MCAP writer (mcap.dev, format version 0): the container of ROS 2 bags, written record by record into a
// caller's ByteSink, with no heap and no buffering of whole records (a record's length is known from its
// fields before its first byte is written).
//
// What it emits, in order:
//   magic 89 4D 43 41 50 30 0D 0A
//   Header (0x01)               profile, library
//   Schema (0x03) / Channel (0x04) / Message (0x05) records, in the caller's order
//   DataEnd (0x0F)              data_section_crc: CRC-32 of every byte from the leading magic up to DataEnd
//   Statistics (0x0B)           the summary section: counts, first/last log time, messages per channel
//   SummaryOffset (0x0E)        one group: the Statistics record
//   Footer (0x02)               summary_start, summary_offset_start, summary_crc (CRC-32 of the summary up
//                               to and including summary_offset_start)
//   magic
// Records are `opcode u8, length u64, content`, little-endian; strings are `u32 byte length, bytes`; maps
// are `u32 byte length, entries`. No chunks, no indexes, no compression: a reader streams the data
// section. A file cut before close() holds whole records up to the last write that returned kOk.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::hal {

// Where the writer's bytes go (a file through a fixed buffer, a memory buffer in tests). A sink that
// returns an error is not written to again by the writer.
class ByteSink {
 public:
  virtual Status write(Span<const std::uint8_t> bytes) = 0;

 protected:
  ~ByteSink() = default;
};

// A sink over a caller's buffer; kBufferTooSmall (and nothing written) when a write does not fit.
class MemoryByteSink final : public ByteSink {
 public:
  explicit MemoryByteSink(Span<std::uint8_t> buffer) : buffer_(buffer) {}
  Status write(Span<const std::uint8_t> bytes) override;
  std::size_t size() const { return size_; }
  Span<const std::uint8_t> bytes() const { return Span<const std::uint8_t>(buffer_.data(), size_); }

 private:
  Span<std::uint8_t> buffer_;
  std::size_t size_ = 0;
};

constexpr std::size_t kMcapMagicSize = 8;
constexpr std::uint8_t kMcapMagic[kMcapMagicSize] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kMcapChannelCapacity = 32;         // channels one file may declare
constexpr std::size_t kMcapSchemaCapacity = 16;          // schemas one file may declare
constexpr std::size_t kMcapMetadataCapacity = 8;         // key/value pairs of one channel's metadata
constexpr std::size_t kMcapRecordHeaderSize = 9;         // opcode u8 + length u64
constexpr std::size_t kMcapStringLengthCapacity = 4096;  // bytes of a name, topic or metadata string

enum class McapOpcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

struct McapMetadataEntry {
  const char* key = "";
  const char* value = "";
};

enum class McapWriterState : std::uint8_t {
  kIdle,    // open() not called yet
  kOpen,    // magic and Header written; records may follow
  kClosed,  // close() wrote the trailing magic
  kFailed,  // the sink returned an error; nothing more is written
};

class McapWriter {
 public:
  explicit McapWriter(ByteSink& sink) : sink_(sink) {}

  // Writes the magic and the Header record. kInvalidArgument when not idle.
  Status open(const char* profile, const char* library);
  // Schema ids are 1..65535 (0 means "no schema" in a Channel). kInvalidArgument for id 0, a repeated id
  // or a null name; kCapacityExceeded past kMcapSchemaCapacity.
  Status add_schema(std::uint16_t id, const char* name, const char* encoding, Span<const std::uint8_t> data);
  // schema_id 0 or a schema added before. kInvalidArgument for a repeated id, an unknown schema or a
  // null string; kCapacityExceeded past kMcapChannelCapacity or kMcapMetadataCapacity.
  Status add_channel(std::uint16_t id, std::uint16_t schema_id, const char* topic,
                     const char* message_encoding, Span<const McapMetadataEntry> metadata = {});
  // kInvalidArgument for a channel not added before.
  Status write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, Span<const std::uint8_t> data);
  // DataEnd, the summary (Statistics), SummaryOffset, Footer and the trailing magic.
  Status close();

  McapWriterState state() const { return state_; }
  std::uint64_t bytes_written() const { return offset_; }
  std::uint64_t message_count() const { return message_count_; }
  std::size_t channel_count() const { return channel_count_; }
  std::size_t schema_count() const { return schema_count_; }

 private:
  struct ChannelEntry {
    std::uint16_t id = 0;
    std::uint64_t message_count = 0;
  };

  Status emit(Span<const std::uint8_t> bytes);
  Status emit_record_header(McapOpcode opcode, std::uint64_t length);
  Status emit_u16(std::uint16_t v);
  Status emit_u32(std::uint32_t v);
  Status emit_u64(std::uint64_t v);
  Status emit_string(const char* s, std::size_t length);
  Status emit_statistics();
  ChannelEntry* find_channel(std::uint16_t id);
  bool has_schema(std::uint16_t id) const;
  Status require_open() const;

  ByteSink& sink_;
  McapWriterState state_ = McapWriterState::kIdle;
  std::uint64_t offset_ = 0;  // bytes written so far: the next record's file offset
  std::uint32_t data_crc_ = 0;
  std::uint32_t summary_crc_ = 0;
  bool in_data_section_ = false;
  bool in_summary_ = false;
  std::uint64_t message_count_ = 0;
  std::uint64_t first_log_time_ns_ = 0;
  std::uint64_t last_log_time_ns_ = 0;
  std::uint16_t schema_ids_[kMcapSchemaCapacity] = {};
  std::size_t schema_count_ = 0;
  ChannelEntry channels_[kMcapChannelCapacity] = {};
  std::size_t channel_count_ = 0;
};

}  // namespace hybridloc::hal
