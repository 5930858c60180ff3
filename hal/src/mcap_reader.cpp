#include "hybridloc/hal/mcap_reader.h"

#include <cstdio>
#include <cstring>

#include "hybridloc/base/crc32.h"
#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal {
namespace {

constexpr std::uint8_t kOpHeader = static_cast<std::uint8_t>(McapOpcode::kHeader);
constexpr std::uint8_t kOpFooter = static_cast<std::uint8_t>(McapOpcode::kFooter);
constexpr std::uint8_t kOpSchema = static_cast<std::uint8_t>(McapOpcode::kSchema);
constexpr std::uint8_t kOpChannel = static_cast<std::uint8_t>(McapOpcode::kChannel);
constexpr std::uint8_t kOpMessage = static_cast<std::uint8_t>(McapOpcode::kMessage);
constexpr std::uint8_t kOpStatistics = static_cast<std::uint8_t>(McapOpcode::kStatistics);
constexpr std::uint8_t kOpDataEnd = static_cast<std::uint8_t>(McapOpcode::kDataEnd);

// Footer fields: summary_start, summary_offset_start, summary_crc.
constexpr std::uint64_t kFooterSize = 8 + 8 + 4;

std::uint64_t get_u64_le(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(get_u32_le(p)) | (static_cast<std::uint64_t>(get_u32_le(p + 4)) << 32);
}

void copy_cstring(char* out, std::size_t capacity, const char* s) {
  std::size_t n = 0;
  while (n + 1 < capacity && s[n] != '\0') {
    out[n] = s[n];
    ++n;
  }
  out[n] = '\0';
}

}  // namespace

Result<std::size_t> MemoryByteSource::read_at(std::uint64_t offset, Span<std::uint8_t> out) {
  if (offset >= bytes_.size()) return std::size_t{0};
  const std::size_t left = bytes_.size() - static_cast<std::size_t>(offset);
  const std::size_t n = out.size() < left ? out.size() : left;
  if (n > 0) std::memcpy(out.data(), bytes_.data() + offset, n);
  return n;
}

McapReader::McapReader(ByteSource& source, McapReaderOptions options)
    : source_(source), options_(options), current_(&source) {
  copy_cstring(reason_, sizeof(reason_), "not opened");
}

// ---- reading through the window ----

bool McapReader::fetch(std::uint64_t offset, std::size_t n) {
  if (n > kMcapReaderWindowSize) return false;
  if (window_source_ == current_ && window_size_ > 0 && offset >= window_offset_ &&
      offset - window_offset_ + n <= window_size_) {
    return true;
  }
  window_source_ = current_;
  const Result<std::size_t> got =
      current_->read_at(offset, Span<std::uint8_t>(window_, kMcapReaderWindowSize));
  if (!got.ok()) {
    io_failed_ = true;
    window_size_ = 0;
    return false;
  }
  window_offset_ = offset;
  window_size_ = got.value();
  return window_size_ >= n;
}

bool McapReader::get_bytes(Cursor* c, std::uint8_t* out, std::size_t n) {
  if (c->status != Status::kOk) return false;
  if (n > c->end - c->pos) {
    c->status = Status::kParseError;
    return false;
  }
  if (out == nullptr) {  // the bytes are inside the record, which is inside the source
    c->pos += n;
    return true;
  }
  while (n > 0) {
    const std::size_t part = n < kMcapReaderWindowSize ? n : kMcapReaderWindowSize;
    if (!fetch(c->pos, part)) {
      c->status = io_failed_ ? Status::kIoError : Status::kParseError;
      return false;
    }
    std::memcpy(out, window_ + (c->pos - window_offset_), part);
    out += part;
    c->pos += part;
    n -= part;
  }
  return true;
}

std::uint16_t McapReader::get_u16(Cursor* c) {
  std::uint8_t b[2] = {};
  return get_bytes(c, b, 2) ? get_u16_le(b) : 0;
}

std::uint32_t McapReader::get_u32(Cursor* c) {
  std::uint8_t b[4] = {};
  return get_bytes(c, b, 4) ? get_u32_le(b) : 0;
}

std::uint64_t McapReader::get_u64(Cursor* c) {
  std::uint8_t b[8] = {};
  return get_bytes(c, b, 8) ? get_u64_le(b) : 0;
}

// A u32-prefixed string into out (zero-terminated). Longer than capacity - 1: kCapacityExceeded, or
// with cut_to_fit its first capacity - 1 bytes (the rest skipped).
bool McapReader::get_string(Cursor* c, char* out, std::size_t capacity, bool cut_to_fit) {
  const std::uint32_t length = get_u32(c);
  if (c->status != Status::kOk) return false;
  if (length > c->end - c->pos) {
    c->status = Status::kParseError;
    return false;
  }
  std::size_t keep = length;
  if (keep + 1 > capacity) {
    if (!cut_to_fit) {
      c->status = Status::kCapacityExceeded;
      return false;
    }
    keep = capacity - 1;
  }
  if (!get_bytes(c, reinterpret_cast<std::uint8_t*>(out), keep)) return false;
  out[keep] = '\0';
  return get_bytes(c, nullptr, length - keep);
}

bool McapReader::skip_prefixed(Cursor* c, std::size_t prefix_size) {
  const std::uint64_t length = prefix_size == 4 ? get_u32(c) : get_u64(c);
  if (c->status != Status::kOk) return false;
  if (length > c->end - c->pos) {
    c->status = Status::kParseError;
    return false;
  }
  c->pos += length;
  return true;
}

bool McapReader::crc_range(std::uint64_t from, std::uint64_t to, std::uint32_t* crc) {
  while (from < to) {
    const std::uint64_t left = to - from;
    const std::size_t part =
        left < kMcapReaderWindowSize ? static_cast<std::size_t>(left) : kMcapReaderWindowSize;
    if (!fetch(from, part)) return false;
    *crc = crc32_ieee_update(*crc, Span<const std::uint8_t>(window_ + (from - window_offset_), part));
    from += part;
  }
  return true;
}

// ---- ends ----

bool McapReader::stop(McapReadEnd end, const char* what, std::uint64_t offset) {
  end_ = end;
  if (end == McapReadEnd::kComplete) {
    copy_cstring(reason_, sizeof(reason_), "complete");
  } else {
    std::snprintf(reason_, sizeof(reason_), "%s at offset %llu", what,
                  static_cast<unsigned long long>(offset));
  }
  return false;
}

// A field cursor failed: what its status says.
bool McapReader::stop_cursor(const Cursor& c, const char* what, std::uint64_t offset) {
  if (c.status == Status::kIoError) return stop(McapReadEnd::kIoError, "the source cannot be read", offset);
  if (c.status == Status::kCapacityExceeded) return stop(McapReadEnd::kCapacityExceeded, what, offset);
  return stop(McapReadEnd::kCorrupt, what, offset);
}

Status McapReader::open() {
  if (opened_) return Status::kInvalidArgument;
  opened_ = true;
  const std::uint64_t size = source_.size();
  std::uint8_t magic[kMcapMagicSize] = {};
  const Result<std::size_t> got = source_.read_at(0, Span<std::uint8_t>(magic, kMcapMagicSize));
  if (!got.ok()) {
    stop(McapReadEnd::kIoError, "the source cannot be read", 0);
    return Status::kIoError;
  }
  const bool prefix = std::memcmp(magic, kMcapMagic, got.value()) == 0;
  if (got.value() < kMcapMagicSize || !prefix) {
    if (prefix) {
      stop(McapReadEnd::kTruncated, "summary missing: the file ends inside the leading magic", got.value());
    } else {
      stop(McapReadEnd::kNotMcap, "not an MCAP file: no leading magic", 0);
    }
    return prefix ? Status::kOk : Status::kParseError;
  }
  pos_ = kMcapMagicSize;
  limit_ = size;
  last_complete_offset_ = kMcapMagicSize;
  McapRecord header;
  if (!read_record(&header)) return end_ == McapReadEnd::kIoError ? Status::kIoError : Status::kOk;
  if (header.opcode != kOpHeader) {
    stop(McapReadEnd::kNotMcap, "not an MCAP file: no Header record after the magic", kMcapMagicSize);
    return Status::kParseError;
  }
  return Status::kOk;
}

Status McapReader::rewind() {
  end_ = McapReadEnd::kReading;
  opened_ = false;
  profile_[0] = library_[0] = '\0';
  window_size_ = 0;
  window_offset_ = 0;
  window_source_ = nullptr;
  current_ = &source_;
  in_decompressed_ = false;
  chunks_decompressed_ = 0;
  pos_ = limit_ = chunk_end_ = 0;
  chunk_cut_ = in_summary_ = io_failed_ = false;
  last_complete_offset_ = messages_read_ = 0;
  chunks_skipped_ = 0;
  data_crc_checked_ = summary_crc_checked_ = false;
  statistics_ = McapStatistics();
  schema_count_ = channel_count_ = 0;
  return open();
}

bool McapReader::next(McapRecord* out) {
  if (!opened_ || end_ != McapReadEnd::kReading) return false;
  McapRecord record;
  if (!read_record(&record)) return false;
  *out = record;
  return true;
}

// At the end of the records of the file or of a chunk.
bool McapReader::leave_container() {
  if (chunk_end_ == 0) {
    return stop(McapReadEnd::kTruncated, "summary missing: the file ends after its last complete record",
                pos_);
  }
  const bool cut = chunk_cut_;
  pos_ = chunk_end_;
  chunk_end_ = 0;
  chunk_cut_ = false;
  current_ = &source_;
  in_decompressed_ = false;
  limit_ = source_.size();
  if (cut) {
    return stop(McapReadEnd::kTruncated, "summary missing: the file ends inside a chunk",
                last_complete_offset_);
  }
  last_complete_offset_ = pos_;
  return true;
}

// Reads records until one to return (an uncompressed chunk is entered, not returned).
bool McapReader::read_record(McapRecord* out) {
  for (;;) {
    if (pos_ == limit_ && !leave_container()) return false;
    if (pos_ == limit_) continue;
    const bool in_chunk = chunk_end_ != 0;
    const bool cut_ok = !in_chunk || chunk_cut_;  // running past the limit is the file's end
    if (limit_ - pos_ < kMcapRecordHeaderSize || !fetch(pos_, kMcapRecordHeaderSize)) {
      if (io_failed_) return stop(McapReadEnd::kIoError, "the source cannot be read", pos_);
      return cut_ok ? stop(McapReadEnd::kTruncated, "summary missing: the file ends inside a record header",
                           pos_)
                    : stop(McapReadEnd::kCorrupt, "a record overruns its chunk", pos_);
    }
    const std::uint8_t* h = window_ + (pos_ - window_offset_);
    *out = McapRecord();
    out->opcode = h[0];
    out->offset = pos_;
    out->length = get_u64_le(h + 1);
    out->in_chunk = in_chunk;
    out->in_summary = in_summary_;
    const std::uint64_t room = limit_ - pos_ - kMcapRecordHeaderSize;
    if (out->length > room) {
      if (!cut_ok) return stop(McapReadEnd::kCorrupt, "a record overruns its chunk", pos_);
      if (out->opcode == kMcapOpChunk && !in_chunk) {
        bool skipped = false;
        if (!enter_chunk(out, limit_, true, &skipped)) return false;
        continue;
      }
      return stop(McapReadEnd::kTruncated, "summary missing: the file ends inside a record", pos_);
    }
    const std::uint64_t record_end = pos_ + kMcapRecordHeaderSize + out->length;
    if (out->opcode == kMcapOpChunk && !in_chunk) {
      bool skipped = false;
      if (!enter_chunk(out, record_end, false, &skipped)) return false;
      if (!skipped) continue;
      return true;
    }
    Cursor c;
    c.pos = pos_ + kMcapRecordHeaderSize;
    c.end = record_end;
    if (!parse_content(out, &c)) return false;
    if (end_ != McapReadEnd::kReading) return false;  // the Footer
    pos_ = record_end;
    if (!in_decompressed_) last_complete_offset_ = record_end;
    return true;
  }
}

bool McapReader::parse_content(McapRecord* out, Cursor* c) {
  switch (out->opcode) {
    case kOpHeader:
      get_string(c, profile_, sizeof(profile_), true);
      get_string(c, library_, sizeof(library_), true);
      return c->status == Status::kOk || stop_cursor(*c, "a Header record's fields overrun it", out->offset);
    case kOpSchema:
      return parse_schema(out, c);
    case kOpChannel:
      return parse_channel(out, c);
    case kOpMessage:
      return parse_message(out, c);
    case kOpStatistics:
      return parse_statistics(c) || stop_cursor(*c, "a Statistics record's fields overrun it", out->offset);
    case kOpDataEnd:
      return parse_data_end(out, c);
    case kOpFooter:
      return parse_footer(out, c);
    default:
      return true;  // indexes, attachments, metadata: returned by opcode only
  }
}

bool McapReader::parse_schema(McapRecord* out, Cursor* c) {
  McapSchemaEntry s;
  s.id = get_u16(c);
  get_string(c, s.name, sizeof(s.name), false);
  get_string(c, s.encoding, sizeof(s.encoding), false);
  s.data_size = get_u32(c);
  s.data_offset = c->pos;
  s.in_decompressed_chunk = in_decompressed_;
  if (c->status == Status::kOk && s.data_size > c->end - c->pos) c->status = Status::kParseError;
  if (c->status != Status::kOk) return stop_cursor(*c, "a Schema record's fields overrun it", out->offset);
  if (s.id == 0) return stop(McapReadEnd::kCorrupt, "a Schema record with id 0", out->offset);
  const McapSchemaEntry* known = find_schema(s.id);
  if (known == nullptr) {
    if (schema_count_ == kMcapReaderSchemaCapacity) {
      return stop(McapReadEnd::kCapacityExceeded, "more schemas than the reader keeps", out->offset);
    }
    schemas_[schema_count_] = s;
    known = &schemas_[schema_count_++];
  }
  out->schema = known;
  return true;
}

bool McapReader::parse_channel(McapRecord* out, Cursor* c) {
  McapChannelEntry ch;
  ch.id = get_u16(c);
  ch.schema_id = get_u16(c);
  get_string(c, ch.topic, sizeof(ch.topic), false);
  get_string(c, ch.message_encoding, sizeof(ch.message_encoding), false);
  skip_prefixed(c, 4);  // metadata
  if (c->status != Status::kOk) return stop_cursor(*c, "a Channel record's fields overrun it", out->offset);
  const McapChannelEntry* known = find_channel(ch.id);
  if (known == nullptr) {
    if (channel_count_ == kMcapReaderChannelCapacity) {
      return stop(McapReadEnd::kCapacityExceeded, "more channels than the reader keeps", out->offset);
    }
    channels_[channel_count_] = ch;
    known = &channels_[channel_count_++];
  }
  out->channel = known;
  out->schema = find_schema(known->schema_id);
  return true;
}

bool McapReader::parse_message(McapRecord* out, Cursor* c) {
  McapMessageInfo& m = out->message;
  m.channel_id = get_u16(c);
  m.sequence = get_u32(c);
  m.log_time_ns = get_u64(c);
  m.publish_time_ns = get_u64(c);
  if (c->status != Status::kOk)
    return stop_cursor(*c, "a Message record shorter than its fields", out->offset);
  m.data_offset = c->pos;
  m.data_size = c->end - c->pos;
  m.in_decompressed_chunk = in_decompressed_;
  for (std::size_t i = 0; i < channel_count_; ++i) {
    if (channels_[i].id == m.channel_id) {
      ++channels_[i].messages;
      out->channel = &channels_[i];
      out->schema = find_schema(channels_[i].schema_id);
    }
  }
  ++messages_read_;
  return true;
}

// A Chunk at the top level: its fields, then either entered (uncompressed; its CRC checked when not 0
// and the chunk is whole) or returned to be skipped (compressed). `end`: the record's end, or the
// file's when cut.
bool McapReader::enter_chunk(McapRecord* out, std::uint64_t end, bool cut, bool* skipped) {
  Cursor c;
  c.pos = out->offset + kMcapRecordHeaderSize;
  c.end = end;
  McapChunkInfo& k = out->chunk;
  k.message_start_time_ns = get_u64(&c);
  k.message_end_time_ns = get_u64(&c);
  k.uncompressed_size = get_u64(&c);
  k.uncompressed_crc = get_u32(&c);
  get_string(&c, k.compression, sizeof(k.compression), true);
  k.records_size = get_u64(&c);
  k.records_offset = c.pos;
  if (c.status != Status::kOk) {
    if (cut && c.status == Status::kParseError) {
      return stop(McapReadEnd::kTruncated, "summary missing: the file ends inside a chunk", out->offset);
    }
    return stop_cursor(c, "a Chunk record's fields overrun it", out->offset);
  }
  const std::uint64_t records_end =
      end - k.records_offset < k.records_size ? end : k.records_offset + k.records_size;
  if (!cut && records_end != k.records_offset + k.records_size) {
    return stop(McapReadEnd::kCorrupt, "a Chunk's records overrun it", out->offset);
  }
  if (k.compression[0] != '\0') {
    if (cut)
      return stop(McapReadEnd::kTruncated, "summary missing: the file ends inside a chunk", out->offset);
    if (enter_compressed(out, end)) return true;
    *skipped = true;  // returned to the caller, unless the chunk was refused
    return end_ == McapReadEnd::kReading;
  }
  if (!cut && options_.check_crcs && k.uncompressed_crc != 0) {
    std::uint32_t crc = 0;
    if (!crc_range(k.records_offset, records_end, &crc)) {
      return stop(io_failed_ ? McapReadEnd::kIoError : McapReadEnd::kCorrupt, "a Chunk cannot be read",
                  out->offset);
    }
    if (crc != k.uncompressed_crc)
      return stop(McapReadEnd::kCrcMismatch, "a Chunk's CRC does not match", out->offset);
  }
  pos_ = k.records_offset;
  limit_ = records_end;
  chunk_end_ = cut ? records_end : end;
  chunk_cut_ = cut;
  return true;
}

bool McapReader::parse_statistics(Cursor* c) {
  McapStatistics& s = statistics_;
  s.message_count = get_u64(c);
  s.schema_count = get_u16(c);
  s.channel_count = get_u32(c);
  s.attachment_count = get_u32(c);
  s.metadata_count = get_u32(c);
  s.chunk_count = get_u32(c);
  s.message_start_time_ns = get_u64(c);
  s.message_end_time_ns = get_u64(c);
  const std::uint32_t map_bytes = get_u32(c);
  if (c->status != Status::kOk) return false;
  if (map_bytes > c->end - c->pos || map_bytes % 10 != 0) {
    c->status = Status::kParseError;
    return false;
  }
  for (std::uint32_t i = 0; i < map_bytes / 10; ++i) {
    const std::uint16_t id = get_u16(c);
    const std::uint64_t count = get_u64(c);
    for (std::size_t k = 0; k < channel_count_; ++k) {
      if (channels_[k].id == id) channels_[k].summary_messages = count;
    }
  }
  s.present = c->status == Status::kOk;
  return s.present;
}

bool McapReader::parse_data_end(McapRecord* out, Cursor* c) {
  const std::uint32_t expected = get_u32(c);
  if (c->status != Status::kOk) return stop_cursor(*c, "a DataEnd record shorter than its CRC", out->offset);
  if (out->in_chunk) return stop(McapReadEnd::kCorrupt, "a DataEnd record inside a chunk", out->offset);
  in_summary_ = true;
  if (!options_.check_crcs || expected == 0) return true;
  std::uint32_t crc = 0;
  if (!crc_range(0, out->offset, &crc)) {
    return stop(io_failed_ ? McapReadEnd::kIoError : McapReadEnd::kCorrupt, "the data section cannot be read",
                out->offset);
  }
  if (crc != expected)
    return stop(McapReadEnd::kCrcMismatch, "the data section CRC does not match", out->offset);
  data_crc_checked_ = true;
  return true;
}

// The Footer: the summary CRC, then the trailing magic; the end of the file either way.
bool McapReader::parse_footer(McapRecord* out, Cursor* c) {
  const std::uint64_t summary_start = get_u64(c);
  get_u64(c);  // summary_offset_start
  const std::uint32_t summary_crc = get_u32(c);
  if (c->status != Status::kOk)
    return stop_cursor(*c, "a Footer record shorter than its fields", out->offset);
  if (out->in_chunk) return stop(McapReadEnd::kCorrupt, "a Footer record inside a chunk", out->offset);
  const std::uint64_t end = out->offset + kMcapRecordHeaderSize + out->length;
  if (options_.check_crcs && summary_crc != 0 && summary_start != 0) {
    std::uint32_t crc = 0;
    const std::uint64_t crc_end = out->offset + kMcapRecordHeaderSize + kFooterSize - 4;
    if (summary_start > out->offset || !crc_range(summary_start, crc_end, &crc)) {
      return stop(io_failed_ ? McapReadEnd::kIoError : McapReadEnd::kCorrupt, "the summary cannot be read",
                  out->offset);
    }
    if (crc != summary_crc)
      return stop(McapReadEnd::kCrcMismatch, "the summary CRC does not match", out->offset);
    summary_crc_checked_ = true;
  }
  pos_ = end;
  last_complete_offset_ = end;
  if (source_.size() - end < kMcapMagicSize || !fetch(end, kMcapMagicSize)) {
    if (io_failed_) return stop(McapReadEnd::kIoError, "the source cannot be read", end);
    return stop(McapReadEnd::kTruncated, "the file ends before the trailing magic", end);
  }
  if (std::memcmp(window_ + (end - window_offset_), kMcapMagic, kMcapMagicSize) != 0) {
    return stop(McapReadEnd::kCorrupt, "no trailing magic after the Footer", end);
  }
  last_complete_offset_ = end + kMcapMagicSize;
  return stop(McapReadEnd::kComplete, "complete", end);
}

Result<std::size_t> McapReader::read_message_data(const McapMessageInfo& message, Span<std::uint8_t> out) {
  return read_range(message.in_decompressed_chunk ? chunk_source_ : source_, message.data_offset,
                    message.data_size, out);
}

Result<std::size_t> McapReader::read_schema_data(const McapSchemaEntry& schema, Span<std::uint8_t> out) {
  if (schema.in_decompressed_chunk) return Status::kOutOfRange;
  return read_range(source_, schema.data_offset, schema.data_size, out);
}

Result<std::size_t> McapReader::read_range(ByteSource& src, std::uint64_t offset, std::uint64_t size,
                                           Span<std::uint8_t> out) {
  if (size > out.size()) return Status::kBufferTooSmall;
  std::size_t done = 0;
  const std::size_t n = static_cast<std::size_t>(size);
  while (done < n) {
    const Result<std::size_t> got = src.read_at(offset + done, out.subspan(done, n - done));
    if (!got.ok()) return Status::kIoError;
    if (got.value() == 0) return Status::kOutOfRange;
    done += got.value();
  }
  return n;
}

// A compressed chunk: through the decompressor (true: entered), or skipped (false, end_ still kReading).
bool McapReader::enter_compressed(McapRecord* out, std::uint64_t end) {
  const McapChunkInfo& k = out->chunk;
  pos_ = end;
  last_complete_offset_ = end;
  const Result<Span<const std::uint8_t>> d = decompressor_ != nullptr
                                                 ? decompressor_->decompress(k, source_)
                                                 : Result<Span<const std::uint8_t>>(Status::kInvalidArgument);
  if (!d.ok()) {
    ++chunks_skipped_;
    return false;
  }
  if (d.value().size() != k.uncompressed_size) {
    return stop(McapReadEnd::kCorrupt, "a compressed Chunk's size does not match", out->offset);
  }
  if (options_.check_crcs && k.uncompressed_crc != 0 && crc32_ieee(d.value()) != k.uncompressed_crc) {
    return stop(McapReadEnd::kCrcMismatch, "a Chunk's CRC does not match", out->offset);
  }
  chunk_source_ = MemoryByteSource(d.value());
  current_ = &chunk_source_;
  in_decompressed_ = true;
  ++chunks_decompressed_;
  pos_ = 0;
  limit_ = d.value().size();
  chunk_end_ = end;
  chunk_cut_ = false;
  return true;
}

const McapChannelEntry* McapReader::find_channel(std::uint16_t id) const {
  for (std::size_t i = 0; i < channel_count_; ++i) {
    if (channels_[i].id == id) return &channels_[i];
  }
  return nullptr;
}

const McapSchemaEntry* McapReader::find_schema(std::uint16_t id) const {
  if (id == 0) return nullptr;
  for (std::size_t i = 0; i < schema_count_; ++i) {
    if (schemas_[i].id == id) return &schemas_[i];
  }
  return nullptr;
}

}  // namespace hybridloc::hal
