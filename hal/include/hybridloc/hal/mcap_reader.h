// MCAP reader (mcap.dev, format version 0): walks a file's records one by one over a caller's
// ByteSource, with no heap. What it reads:
//   the leading magic, Header (profile, library), Schema (id, name, encoding; the schema text stays in
//   the file: read_schema_data), Channel (id, schema, topic, message encoding; metadata skipped),
//   Message (channel, sequence, times and where its data is: read_message_data into a caller buffer),
//   Chunk: an uncompressed chunk is entered and its records are returned as the others (in_chunk); a
//   compressed one too when the caller gave a McapChunkDecompressor that takes its compression (host
//   code: zstd, lz4), else it is returned once, its compression named, and skipped (McapRecord::chunk);
//   DataEnd (its data-section CRC checked when not 0), the summary (Statistics read; Schema and Channel
//   records repeated there are returned with in_summary), Footer (the summary CRC checked when not 0)
//   and the trailing magic. Other records (indexes, attachments, metadata) are returned by opcode only.
// Every record's length is checked against its container (the file or its chunk) before it is read.
// A file cut anywhere (a power cut while recording) stops at its last complete record: the reader then
// says why (McapReadEnd::kTruncated, end_reason() "summary missing: the file ends inside a record at
// offset N"), how many messages it returned and where the last complete record ended.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/mcap_writer.h"

namespace hybridloc::hal {

// Where the reader's bytes come from (a file by pread in hal/linux, a memory buffer in tests).
class ByteSource {
 public:
  // Copies up to out.size() bytes from `offset` into out; returns how many (fewer only at the end of
  // the source; 0 at or past it). kIoError when the source cannot be read.
  virtual Result<std::size_t> read_at(std::uint64_t offset, Span<std::uint8_t> out) = 0;
  virtual std::uint64_t size() const = 0;

 protected:
  ~ByteSource() = default;
};

// A source over a caller's bytes (which must outlive it).
class MemoryByteSource final : public ByteSource {
 public:
  explicit MemoryByteSource(Span<const std::uint8_t> bytes) : bytes_(bytes) {}
  Result<std::size_t> read_at(std::uint64_t offset, Span<std::uint8_t> out) override;
  std::uint64_t size() const override { return bytes_.size(); }

 private:
  Span<const std::uint8_t> bytes_;
};

// Opcodes the reader knows beyond the writer's (McapOpcode).
constexpr std::uint8_t kMcapOpChunk = 0x06;
constexpr std::uint8_t kMcapOpMessageIndex = 0x07;
constexpr std::uint8_t kMcapOpChunkIndex = 0x08;
constexpr std::uint8_t kMcapOpAttachment = 0x09;
constexpr std::uint8_t kMcapOpAttachmentIndex = 0x0A;
constexpr std::uint8_t kMcapOpMetadata = 0x0C;
constexpr std::uint8_t kMcapOpMetadataIndex = 0x0D;

constexpr std::size_t kMcapReaderSchemaCapacity = 64;    // schemas of one file the reader keeps
constexpr std::size_t kMcapReaderChannelCapacity = 64;   // channels of one file the reader keeps
constexpr std::size_t kMcapReaderNameCapacity = 128;     // bytes of a schema name, zero included
constexpr std::size_t kMcapReaderTopicCapacity = 256;    // bytes of a topic, zero included
constexpr std::size_t kMcapReaderEncodingCapacity = 32;  // bytes of an encoding or compression name
constexpr std::size_t kMcapReaderProfileCapacity = 32;   // bytes of the Header's profile
constexpr std::size_t kMcapReaderLibraryCapacity = 96;   // bytes of the Header's library (cut)
constexpr std::size_t kMcapReaderWindowSize = 4096;      // the reader's read-ahead buffer
// The reason sentence (end_reason()).
constexpr std::size_t kMcapReaderReasonCapacity = 160;

struct McapSchemaEntry {
  std::uint16_t id = 0;
  bool in_decompressed_chunk = false;               // declared in a compressed chunk: its text is not kept
  char name[kMcapReaderNameCapacity] = {};          // "sensor_msgs/msg/LaserScan"
  char encoding[kMcapReaderEncodingCapacity] = {};  // "ros2msg"
  std::uint64_t data_offset = 0;                    // the schema text in the source
  std::uint32_t data_size = 0;
};

struct McapChannelEntry {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: none
  char topic[kMcapReaderTopicCapacity] = {};
  char message_encoding[kMcapReaderEncodingCapacity] = {};  // "cdr"
  std::uint64_t messages = 0;                               // messages of this channel returned so far
  std::uint64_t summary_messages = 0;  // as the Statistics record counts them (0 without one)
};

struct McapMessageInfo {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::uint64_t data_offset = 0;  // the message bytes in the source (or in the decompressed chunk)
  std::uint64_t data_size = 0;
  // Read from a decompressed chunk: its data can be read until the next compressed chunk is entered.
  bool in_decompressed_chunk = false;
};

struct McapChunkInfo {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  char compression[kMcapReaderEncodingCapacity] = {};  // "" (entered, never returned), "zstd", "lz4"
  std::uint64_t records_offset = 0;                    // the (compressed) records in the source
  std::uint64_t records_size = 0;
};

struct McapStatistics {
  bool present = false;
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
};

// One record as next() returns it. Only the fields of its opcode are meaningful.
struct McapRecord {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;                   // of its opcode byte in the source
  std::uint64_t length = 0;                   // of its content
  bool in_chunk = false;                      // read from inside an uncompressed chunk
  bool in_summary = false;                    // after DataEnd
  McapMessageInfo message;                    // kMessage
  const McapChannelEntry* channel = nullptr;  // kMessage (null: a channel never declared), kChannel
  const McapSchemaEntry* schema = nullptr;    // kSchema; kChannel and kMessage: the channel's (or null)
  McapChunkInfo chunk;                        // kMcapOpChunk: a compressed chunk, skipped
};

enum class McapReadEnd : std::uint8_t {
  kReading,           // open() succeeded and next() has not returned false yet
  kComplete,          // the Footer and the trailing magic were read (CRCs checked)
  kTruncated,         // the file ends before its Footer: inside a record or after a complete one
  kNotMcap,           // no leading magic, or no Header record after it
  kCorrupt,           // a record that does not fit its container or whose fields overrun it
  kCrcMismatch,       // the data-section or summary CRC (or an uncompressed chunk's) does not match
  kCapacityExceeded,  // more schemas or channels than the reader keeps, or a name past its capacity
  kIoError,           // the source failed
};

// Decompresses a compressed chunk's records for the reader: the uncompressed bytes (exactly
// chunk.uncompressed_size), which must stay valid until the next call. Any error: the chunk is skipped
// as unsupported (kInvalidArgument for a compression it does not know). Host code (it may allocate).
class McapChunkDecompressor {
 public:
  virtual Result<Span<const std::uint8_t>> decompress(const McapChunkInfo& chunk, ByteSource& file) = 0;

 protected:
  ~McapChunkDecompressor() = default;
};

struct McapReaderOptions {
  bool check_crcs = true;  // reads every byte once more to check the CRCs that are not 0
};

class McapReader {
 public:
  explicit McapReader(ByteSource& source, McapReaderOptions options = {});

  // Reads the leading magic and the Header. On failure next() returns false at once and end() says
  // why (kNotMcap, kTruncated, kIoError); the Status is kParseError, kIoError or kOk.
  Status open();
  // The next record, or false at the end of the file (end() says how it ended).
  bool next(McapRecord* out);
  // Forgets everything read and opens the source again (a replay that starts over; the source may have
  // grown). Same results as open().
  Status rewind();

  // The message's bytes into out; returns their count. kBufferTooSmall when out is shorter (nothing
  // read); kIoError, or kOutOfRange when the source no longer holds them.
  Result<std::size_t> read_message_data(const McapMessageInfo& message, Span<std::uint8_t> out);
  // A schema's text (the .msg definition), the same way (kOutOfRange for one declared in a compressed
  // chunk: not kept).
  Result<std::size_t> read_schema_data(const McapSchemaEntry& schema, Span<std::uint8_t> out);

  McapReadEnd end() const { return end_; }
  // A sentence for people: "complete", "summary missing: ...", "data section CRC mismatch ..." .
  const char* end_reason() const { return reason_; }
  // Where the last complete record ended (the file's size when complete).
  std::uint64_t last_complete_offset() const { return last_complete_offset_; }
  std::uint64_t messages_read() const { return messages_read_; }
  // Compressed chunks skipped (their messages are not counted in messages_read()).
  std::uint32_t chunks_skipped() const { return chunks_skipped_; }
  // Compressed chunks read through the decompressor.
  std::uint32_t chunks_decompressed() const { return chunks_decompressed_; }
  // Before open(): compressed chunks go through `d` (null: skipped).
  void set_decompressor(McapChunkDecompressor* d) { decompressor_ = d; }
  const char* profile() const { return profile_; }
  const char* library() const { return library_; }
  const McapStatistics& statistics() const { return statistics_; }
  bool data_crc_checked() const { return data_crc_checked_; }
  bool summary_crc_checked() const { return summary_crc_checked_; }

  // The schemas and channels declared so far.
  Span<const McapSchemaEntry> schemas() const { return Span<const McapSchemaEntry>(schemas_, schema_count_); }
  Span<const McapChannelEntry> channels() const {
    return Span<const McapChannelEntry>(channels_, channel_count_);
  }
  const McapChannelEntry* find_channel(std::uint16_t id) const;
  const McapSchemaEntry* find_schema(std::uint16_t id) const;

 private:
  // A field cursor over [pos, end) of the source, read through the window; the first error sticks
  // (kParseError: a field overruns its record; kCapacityExceeded: a string past its capacity; kIoError).
  struct Cursor {
    std::uint64_t pos = 0;
    std::uint64_t end = 0;
    Status status = Status::kOk;
  };

  bool fetch(std::uint64_t offset, std::size_t n);  // makes [offset, offset + n) hold in the window
  bool get_bytes(Cursor* c, std::uint8_t* out, std::size_t n);  // out null: skip
  std::uint16_t get_u16(Cursor* c);
  std::uint32_t get_u32(Cursor* c);
  std::uint64_t get_u64(Cursor* c);
  bool get_string(Cursor* c, char* out, std::size_t capacity, bool cut_to_fit);
  bool skip_prefixed(Cursor* c, std::size_t prefix_size);  // a u32/u64-prefixed byte field
  bool crc_range(std::uint64_t from, std::uint64_t to, std::uint32_t* crc);
  Result<std::size_t> read_range(ByteSource& src, std::uint64_t offset, std::uint64_t size,
                                 Span<std::uint8_t> out);

  bool stop(McapReadEnd end, const char* what, std::uint64_t offset);  // always false
  bool stop_cursor(const Cursor& c, const char* what, std::uint64_t offset);
  bool read_record(McapRecord* out);
  bool leave_container();
  bool enter_chunk(McapRecord* out, std::uint64_t end, bool cut, bool* skipped);
  bool enter_compressed(McapRecord* out, std::uint64_t end);
  bool parse_content(McapRecord* out, Cursor* c);
  bool parse_schema(McapRecord* out, Cursor* c);
  bool parse_channel(McapRecord* out, Cursor* c);
  bool parse_message(McapRecord* out, Cursor* c);
  bool parse_statistics(Cursor* c);
  bool parse_data_end(McapRecord* out, Cursor* c);
  bool parse_footer(McapRecord* out, Cursor* c);

  ByteSource& source_;
  McapReaderOptions options_;
  ByteSource* current_ = nullptr;  // source_, or chunk_source_ inside a decompressed chunk
  MemoryByteSource chunk_source_{Span<const std::uint8_t>()};
  McapChunkDecompressor* decompressor_ = nullptr;
  bool in_decompressed_ = false;
  std::uint32_t chunks_decompressed_ = 0;
  McapReadEnd end_ = McapReadEnd::kReading;
  bool opened_ = false;
  char reason_[kMcapReaderReasonCapacity] = {};
  char profile_[kMcapReaderProfileCapacity] = {};
  char library_[kMcapReaderLibraryCapacity] = {};

  std::uint8_t window_[kMcapReaderWindowSize] = {};
  std::uint64_t window_offset_ = 0;
  std::size_t window_size_ = 0;
  const ByteSource* window_source_ = nullptr;

  std::uint64_t pos_ = 0;        // the next record's offset
  std::uint64_t limit_ = 0;      // where the records of the current container end
  std::uint64_t chunk_end_ = 0;  // the end of the chunk being read (0: not in one)
  bool chunk_cut_ = false;       // the chunk being read is cut by the end of the file
  bool in_summary_ = false;
  std::uint64_t last_complete_offset_ = 0;
  std::uint64_t messages_read_ = 0;
  std::uint32_t chunks_skipped_ = 0;

  bool io_failed_ = false;
  bool data_crc_checked_ = false;
  bool summary_crc_checked_ = false;

  McapStatistics statistics_;
  McapSchemaEntry schemas_[kMcapReaderSchemaCapacity] = {};
  std::size_t schema_count_ = 0;
  McapChannelEntry channels_[kMcapReaderChannelCapacity] = {};
  std::size_t channel_count_ = 0;
};

}  // namespace hybridloc::hal
