#include "hybridloc/hal/mcap_reader.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/base/crc32.h"
#include "hybridloc/hal/file_byte_source.h"
#include "hybridloc/hal/ros2_cdr.h"
#include "hybridloc/hal/ros2_cdr_reader.h"
#include "mapping/mcap_walk_writer.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using hybridloc::test::McapBytes;
using hybridloc::test::McapWalkWriter;

namespace {

constexpr std::uint8_t kOpMessage = static_cast<std::uint8_t>(McapOpcode::kMessage);

// A small walk: two scans with odometry, a view (joints, features), a node mark.
McapBytes small_walk() {
  McapWalkWriter w;
  const std::vector<std::pair<double, double>> pts = {{1000, 0}, {0, 2000}, {-1500, -10}};
  w.scan(1000000000ull, 0, 0, 0, pts);
  w.scan(1200000000ull, 100, 0, 0.1, pts);
  w.message(McapWalkWriter::kJoints, 1300000000ull, test::cdr_joint_state(1300000000ull, 0.5, -0.1));
  test::TestFeature f;
  f.u_px = 12.5f;
  f.v_px = 40.0f;
  f.strength = 3.0f;
  f.x_m = 1.0;
  f.y_m = 2.0;
  f.z_m = 0.5;
  f.descriptor = {1.0f, 2.0f, 3.0f};
  w.message(McapWalkWriter::kFeatures, 1300000000ull,
            test::cdr_view_features(1300000000ull, "kitchen", 0, 0, 0.5, -0.1, 3, {f, f}));
  w.message(McapWalkWriter::kNode, 1400000000ull, test::cdr_node_mark(1200000000ull, "kitchen", 0, 1));
  return w.close();
}

struct Walked {
  McapReadEnd end = McapReadEnd::kReading;
  std::uint64_t messages = 0;
  std::vector<std::uint64_t> message_ends;  // record end offsets
  std::uint64_t last_complete = 0;
  std::string reason;
};

Walked walk(const McapBytes& bytes, std::size_t size) {
  MemoryByteSource src(Span<const std::uint8_t>(bytes.data(), size));
  McapReader r(src);
  Walked out;
  (void)r.open();
  McapRecord rec;
  std::uint8_t buf[16384];
  while (r.next(&rec)) {
    if (rec.opcode == kOpMessage) {
      out.message_ends.push_back(rec.offset + kMcapRecordHeaderSize + rec.length);
      const Result<std::size_t> n = r.read_message_data(rec.message, Span<std::uint8_t>(buf, sizeof buf));
      CHECK(n.ok());
    }
  }
  out.end = r.end();
  out.messages = r.messages_read();
  out.last_complete = r.last_complete_offset();
  out.reason = r.end_reason();
  return out;
}

void append_u16(McapBytes& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void append_u32(McapBytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void append_u64(McapBytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void append_string(McapBytes& b, const std::string& s) {
  append_u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
void append_record(McapBytes& b, std::uint8_t op, const McapBytes& content) {
  b.push_back(op);
  append_u64(b, content.size());
  b.insert(b.end(), content.begin(), content.end());
}

// A file of one chunk (schema, channel, three messages inside), as @mcap/core writes them.
McapBytes chunked_file(const std::string& compression, bool with_crc, std::uint8_t xor_key = 0) {
  McapBytes inner;
  McapBytes schema;
  append_u16(schema, 1);
  append_string(schema, "hybridloc_msgs/msg/NodeMark");
  append_string(schema, "ros2msg");
  append_string(schema, "string node");
  append_record(inner, 0x03, schema);
  McapBytes channel;
  append_u16(channel, 7);
  append_u16(channel, 1);
  append_string(channel, "/hybridloc/node");
  append_string(channel, "cdr");
  append_u32(channel, 0);
  append_record(inner, 0x04, channel);
  for (std::uint32_t i = 0; i < 3; ++i) {
    McapBytes m;
    append_u16(m, 7);
    append_u32(m, i);
    append_u64(m, 100 + i);
    append_u64(m, 100 + i);
    const McapBytes data = test::cdr_node_mark(100 + i, "hall", i, 4);
    m.insert(m.end(), data.begin(), data.end());
    append_record(inner, 0x05, m);
  }
  McapBytes f(kMcapMagic, kMcapMagic + kMcapMagicSize);
  McapBytes header;
  append_string(header, "ros2");
  append_string(header, "test");
  append_record(f, 0x01, header);
  McapBytes chunk;
  append_u64(chunk, 100);
  append_u64(chunk, 102);
  append_u64(chunk, inner.size());
  append_u32(chunk, with_crc ? crc32_ieee(Span<const std::uint8_t>(inner.data(), inner.size())) : 0);
  append_string(chunk, compression);
  append_u64(chunk, inner.size());
  for (std::uint8_t b : inner) chunk.push_back(static_cast<std::uint8_t>(b ^ xor_key));
  append_record(f, 0x06, chunk);
  McapBytes index;  // a MessageIndex: returned by opcode
  append_u16(index, 7);
  append_u32(index, 0);
  append_record(f, 0x07, index);
  McapBytes data_end;
  append_u32(data_end, 0);
  append_record(f, 0x0F, data_end);
  McapBytes footer;
  append_u64(footer, 0);
  append_u64(footer, 0);
  append_u32(footer, 0);
  append_record(f, 0x02, footer);
  f.insert(f.end(), kMcapMagic, kMcapMagic + kMcapMagicSize);
  return f;
}

}  // namespace

TEST_GROUP(McapReader){};

TEST(McapReader, ReadsWhatTheWriterWrote) {
  const McapBytes file = small_walk();
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  McapReader r(src);
  CHECK(ok(r.open()));
  STRCMP_EQUAL("ros2", r.profile());
  STRCMP_EQUAL("hybridloc tests", r.library());
  McapRecord rec;
  int scans = 0, odoms = 0, features = 0, marks = 0;
  std::uint8_t buf[16384];
  while (r.next(&rec)) {
    if (rec.opcode != kOpMessage) continue;
    CHECK(rec.channel != nullptr);
    CHECK(rec.schema != nullptr);
    const Result<std::size_t> n = r.read_message_data(rec.message, Span<std::uint8_t>(buf, sizeof buf));
    CHECK(n.ok());
    const Span<const std::uint8_t> data(buf, n.value());
    if (std::strcmp(rec.channel->topic, "/scan") == 0) {
      STRCMP_EQUAL("sensor_msgs/msg/LaserScan", rec.schema->name);
      CdrLaserScan s;
      CHECK(ok(decode_laser_scan(data, &s)));
      LONGS_EQUAL(1440, s.ranges_m.size());
      DOUBLES_EQUAL(1.0, s.ranges_m[720], 1e-6);  // the point at bearing 0
      CHECK(std::isinf(s.ranges_m[0]));
      CHECK(cdr_string_equals(s.header.frame_id, "base_link"));
      ++scans;
    } else if (std::strcmp(rec.channel->topic, "/odom") == 0) {
      CdrOdometryPose o;
      CHECK(ok(decode_odometry_pose(data, &o)));
      CHECK(o.header.stamp_ns() == rec.message.log_time_ns);
      if (odoms == 1) {
        DOUBLES_EQUAL(0.1, o.position_m[0], 1e-12);
        DOUBLES_EQUAL(0.1, o.yaw_rad(), 1e-12);
      }
      DOUBLES_EQUAL(-1.0, o.covariance0, 0.0);
      ++odoms;
    } else if (std::strcmp(rec.channel->topic, "/hybridloc/features") == 0) {
      CdrViewFeatures v;
      CHECK(ok(decode_view_features(data, &v)));
      CHECK(cdr_string_equals(v.node, "kitchen"));
      LONGS_EQUAL(2, v.features);
      LONGS_EQUAL(3, v.descriptor_dim);
      DOUBLES_EQUAL(12.5, v.u_px[1], 0.0);
      DOUBLES_EQUAL(40.0, v.v_px[0], 0.0);
      DOUBLES_EQUAL(0.5, v.points_m[5], 0.0);
      DOUBLES_EQUAL(3.0, v.descriptors[5], 0.0);
      DOUBLES_EQUAL(0.5, v.pan_rad, 0.0);
      ++features;
    } else if (std::strcmp(rec.channel->topic, "/hybridloc/node") == 0) {
      CdrNodeMark m;
      CHECK(ok(decode_node_mark(data, &m)));
      CHECK(cdr_string_equals(m.node, "kitchen"));
      LONGS_EQUAL(1, m.views);
      CHECK(m.header.stamp_ns() == 1200000000ull);
      ++marks;
    } else if (std::strcmp(rec.channel->topic, "/pan_tilt/joint_states") == 0) {
      CdrJointState j;
      CHECK(ok(decode_joint_state(data, &j)));
      double pan = 0.0, tilt = 0.0;
      CHECK(j.position_of("pan", &pan));
      CHECK(j.position_of("tilt", &tilt));
      CHECK_FALSE(j.position_of("pa", &tilt));
      DOUBLES_EQUAL(0.5, pan, 0.0);
      DOUBLES_EQUAL(-0.1, tilt, 0.0);
    }
  }
  CHECK(r.end() == McapReadEnd::kComplete);
  STRCMP_EQUAL("complete", r.end_reason());
  LONGS_EQUAL(2, scans);
  LONGS_EQUAL(2, odoms);
  LONGS_EQUAL(1, features);
  LONGS_EQUAL(1, marks);
  LONGS_EQUAL(7, r.messages_read());
  CHECK(r.data_crc_checked());
  CHECK(r.summary_crc_checked());
  CHECK(r.statistics().present);
  LONGS_EQUAL(7, r.statistics().message_count);
  CHECK(r.last_complete_offset() == file.size());
  // Again from the start: the same records.
  CHECK(ok(r.rewind()));
  std::uint64_t again = 0;
  while (r.next(&rec)) again += rec.opcode == kOpMessage ? 1 : 0;
  LONGS_EQUAL(7, again);
  CHECK(r.end() == McapReadEnd::kComplete);
  const McapChannelEntry* scan = nullptr;
  for (const McapChannelEntry& c : r.channels()) {
    if (std::strcmp(c.topic, "/scan") == 0) scan = &c;
  }
  CHECK(scan != nullptr);
  LONGS_EQUAL(2, scan->messages);
  LONGS_EQUAL(2, scan->summary_messages);
  CHECK(!r.next(&rec));
}

TEST(McapReader, EveryCutStopsAtTheLastCompleteRecord) {
  const McapBytes file = small_walk();
  const Walked whole = walk(file, file.size());
  CHECK(whole.end == McapReadEnd::kComplete);
  LONGS_EQUAL(7, whole.message_ends.size());
  for (std::size_t cut = 0; cut < file.size(); ++cut) {
    const Walked w = walk(file, cut);
    std::uint64_t expected = 0;
    for (std::uint64_t end : whole.message_ends) expected += end <= cut ? 1 : 0;
    if (w.messages != expected || w.end != McapReadEnd::kTruncated || w.last_complete > cut) {
      char what[200];
      std::snprintf(what, sizeof what, "cut at %zu: %llu messages (expected %llu), %s", cut,
                    static_cast<unsigned long long>(w.messages), static_cast<unsigned long long>(expected),
                    w.reason.c_str());
      FAIL(what);
    }
    if (cut >= kMcapMagicSize)
      CHECK(w.reason.find("summary missing") == 0 || w.reason.find("trailing") != std::string::npos);
  }
}

TEST(McapReader, NamesATruncationWithTheOffsetOfTheLastCompleteRecord) {
  const McapBytes file = small_walk();
  const Walked whole = walk(file, file.size());
  const std::size_t cut = static_cast<std::size_t>(whole.message_ends[3] + 12);
  const Walked w = walk(file, cut);
  LONGS_EQUAL(4, w.messages);
  CHECK(w.last_complete == whole.message_ends[3]);
  const std::string expected =
      "summary missing: the file ends inside a record at offset " + std::to_string(whole.message_ends[3]);
  STRCMP_EQUAL(expected.c_str(), w.reason.c_str());
}

TEST(McapReader, ChecksTheDataAndSummaryCrcs) {
  const McapBytes file = small_walk();
  const Walked whole = walk(file, file.size());
  McapBytes bad = file;
  bad[static_cast<std::size_t>(whole.message_ends[0]) - 3] ^= 0x40;  // inside the first message's data
  Walked w = walk(bad, bad.size());
  CHECK(w.end == McapReadEnd::kCrcMismatch);
  CHECK(w.reason.find("data section CRC") != std::string::npos);
  bad = file;
  bad[bad.size() - kMcapMagicSize - 9 - 20 - 30] ^= 0x01;  // inside the summary, before the Footer
  w = walk(bad, bad.size());
  CHECK(w.end == McapReadEnd::kCrcMismatch || w.end == McapReadEnd::kCorrupt);
  // Not checked when asked not to.
  MemoryByteSource src(Span<const std::uint8_t>(bad.data(), bad.size()));
  McapReaderOptions no_crcs;
  no_crcs.check_crcs = false;
  McapReader r(src, no_crcs);
  CHECK(ok(r.open()));
  McapRecord rec;
  while (r.next(&rec)) {
  }
  CHECK(r.end() != McapReadEnd::kCrcMismatch);
}

TEST(McapReader, RefusesWhatIsNotMcap) {
  const std::uint8_t text[] = "hello, this is not an mcap file at all";
  MemoryByteSource src(Span<const std::uint8_t>(text, sizeof text));
  McapReader r(src);
  CHECK(r.open() == Status::kParseError);
  CHECK(r.end() == McapReadEnd::kNotMcap);
  McapRecord rec;
  CHECK_FALSE(r.next(&rec));
  // A magic followed by a record that is not a Header.
  McapBytes f(kMcapMagic, kMcapMagic + kMcapMagicSize);
  append_record(f, 0x0F, McapBytes(4, 0));
  MemoryByteSource src2(Span<const std::uint8_t>(f.data(), f.size()));
  McapReader r2(src2);
  CHECK(r2.open() == Status::kParseError);
  CHECK(r2.end() == McapReadEnd::kNotMcap);
}

TEST(McapReader, EntersUncompressedChunks) {
  const McapBytes file = chunked_file("", true);
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  McapReader r(src);
  CHECK(ok(r.open()));
  McapRecord rec;
  std::uint32_t stations = 0;
  bool saw_index = false;
  std::uint8_t buf[256];
  while (r.next(&rec)) {
    if (rec.opcode == kMcapOpMessageIndex) saw_index = true;
    if (rec.opcode != kOpMessage) continue;
    CHECK(rec.in_chunk);
    CHECK(rec.channel != nullptr);
    STRCMP_EQUAL("/hybridloc/node", rec.channel->topic);
    const Result<std::size_t> n = r.read_message_data(rec.message, Span<std::uint8_t>(buf, sizeof buf));
    CHECK(n.ok());
    CdrNodeMark m;
    CHECK(ok(decode_node_mark(Span<const std::uint8_t>(buf, n.value()), &m)));
    CHECK(cdr_string_equals(m.node, "hall"));
    stations += m.station;
  }
  CHECK(r.end() == McapReadEnd::kComplete);
  CHECK(saw_index);
  LONGS_EQUAL(3, r.messages_read());
  LONGS_EQUAL(0 + 1 + 2, stations);
  // A bad chunk CRC.
  McapBytes bad = file;
  bad[bad.size() - 80] ^= 0x10;  // inside the last message
  CHECK(walk(bad, bad.size()).end == McapReadEnd::kCrcMismatch);
}

TEST(McapReader, ACutChunkGivesItsWholeRecords) {
  const McapBytes file = chunked_file("", true);
  const Walked whole = walk(file, file.size());
  LONGS_EQUAL(3, whole.message_ends.size());
  for (std::size_t cut = 0; cut < file.size(); ++cut) {
    const Walked w = walk(file, cut);
    std::uint64_t expected = 0;
    for (std::uint64_t end : whole.message_ends) expected += end <= cut ? 1 : 0;
    if (w.messages != expected || w.end != McapReadEnd::kTruncated) {
      char what[160];
      std::snprintf(what, sizeof what, "cut at %zu: %llu messages, %s", cut,
                    static_cast<unsigned long long>(w.messages), w.reason.c_str());
      FAIL(what);
    }
  }
}

TEST(McapReader, SkipsACompressedChunkByName) {
  const McapBytes file = chunked_file("zstd", false);
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  McapReader r(src);
  CHECK(ok(r.open()));
  McapRecord rec;
  int chunks = 0;
  while (r.next(&rec)) {
    if (rec.opcode == kMcapOpChunk) {
      STRCMP_EQUAL("zstd", rec.chunk.compression);
      CHECK(rec.chunk.records_size > 0);
      ++chunks;
    }
  }
  LONGS_EQUAL(1, chunks);
  LONGS_EQUAL(1, r.chunks_skipped());
  LONGS_EQUAL(0, r.messages_read());
  CHECK(r.end() == McapReadEnd::kComplete);
}

namespace {
// A "compression" for the test: every byte XOR 0x5A, into a fixed buffer.
class XorDecompressor final : public McapChunkDecompressor {
 public:
  Result<Span<const std::uint8_t>> decompress(const McapChunkInfo& chunk, ByteSource& file) override {
    if (std::strcmp(chunk.compression, "xor") != 0) return Status::kInvalidArgument;
    if (chunk.records_size > sizeof(buf_)) return Status::kBufferTooSmall;
    const Result<std::size_t> n = file.read_at(
        chunk.records_offset, Span<std::uint8_t>(buf_, static_cast<std::size_t>(chunk.records_size)));
    if (!n.ok()) return n.status();
    for (std::size_t i = 0; i < n.value(); ++i) buf_[i] ^= 0x5A;
    ++calls;
    return Span<const std::uint8_t>(buf_, n.value());
  }
  int calls = 0;

 private:
  std::uint8_t buf_[4096] = {};
};
}  // namespace

TEST(McapReader, ADecompressorOpensCompressedChunks) {
  const McapBytes file = chunked_file("xor", true, 0x5A);
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  XorDecompressor xor_chunks;
  McapReader r(src);
  r.set_decompressor(&xor_chunks);
  CHECK(ok(r.open()));
  McapRecord rec;
  std::uint8_t buf[256];
  std::uint32_t stations = 0;
  while (r.next(&rec)) {
    if (rec.opcode != kOpMessage) continue;
    CHECK(rec.message.in_decompressed_chunk);
    const Result<std::size_t> n = r.read_message_data(rec.message, Span<std::uint8_t>(buf, sizeof buf));
    CHECK(n.ok());
    CdrNodeMark m;
    CHECK(ok(decode_node_mark(Span<const std::uint8_t>(buf, n.value()), &m)));
    stations += m.station;
  }
  CHECK_TEXT(r.end() == McapReadEnd::kComplete, r.end_reason());
  LONGS_EQUAL(3, r.messages_read());
  LONGS_EQUAL(3, stations);
  LONGS_EQUAL(1, r.chunks_decompressed());
  LONGS_EQUAL(0, r.chunks_skipped());
  LONGS_EQUAL(1, xor_chunks.calls);
  CHECK(r.last_complete_offset() == file.size());
  // Another compression: skipped by name.
  const McapBytes other = chunked_file("zstd", false);
  MemoryByteSource src2(Span<const std::uint8_t>(other.data(), other.size()));
  McapReader r2(src2);
  r2.set_decompressor(&xor_chunks);
  CHECK(ok(r2.open()));
  while (r2.next(&rec)) {
  }
  LONGS_EQUAL(1, r2.chunks_skipped());
  LONGS_EQUAL(0, r2.messages_read());
  // A wrong CRC of the uncompressed records.
  McapBytes bad = chunked_file("xor", true, 0x5A);
  bad[bad.size() - 80] ^= 0x01;
  MemoryByteSource src3(Span<const std::uint8_t>(bad.data(), bad.size()));
  McapReader r3(src3);
  r3.set_decompressor(&xor_chunks);
  CHECK(ok(r3.open()));
  while (r3.next(&rec)) {
  }
  CHECK(r3.end() == McapReadEnd::kCrcMismatch);
}

TEST(McapReader, ARecordOverrunningItsChunkIsCorrupt) {
  McapBytes file = chunked_file("", false);
  // The first record in the chunk (the schema) says it is longer than the chunk.
  const std::size_t header_end = kMcapMagicSize + 9 + 4 + 4 + 4 + 4;
  const std::size_t inner = header_end + 9 + 8 + 8 + 8 + 4 + 4 + 8;
  CHECK_EQUAL(0x03, file[inner]);
  file[inner + 1 + 2] = 0x7F;
  const Walked w = walk(file, file.size());
  CHECK(w.end == McapReadEnd::kCorrupt);
  CHECK(w.reason.find("overruns its chunk") != std::string::npos);
}

TEST(McapReader, ReadingAllocatesNothing) {
  const McapBytes file = small_walk();
  static std::uint8_t buf[16384];
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  static McapReader r(src);
  test::HeapGuard guard;
  CHECK(ok(r.open()));
  McapRecord rec;
  std::size_t decoded = 0;
  while (r.next(&rec)) {
    if (rec.opcode != kOpMessage) continue;
    const Result<std::size_t> n = r.read_message_data(rec.message, Span<std::uint8_t>(buf, sizeof buf));
    const Span<const std::uint8_t> data(buf, n.value());
    CdrLaserScan s;
    CdrOdometryPose o;
    CdrViewFeatures v;
    CdrNodeMark m;
    CdrJointState j;
    decoded += ok(decode_laser_scan(data, &s)) || ok(decode_odometry_pose(data, &o)) ||
                       ok(decode_view_features(data, &v)) || ok(decode_node_mark(data, &m)) ||
                       ok(decode_joint_state(data, &j))
                   ? 1
                   : 0;
  }
  LONGS_EQUAL(0, guard.stop());
  LONGS_EQUAL(7, decoded);
}

TEST(McapReader, MessageDataNeedsABigEnoughBuffer) {
  const McapBytes file = small_walk();
  MemoryByteSource src(Span<const std::uint8_t>(file.data(), file.size()));
  McapReader r(src);
  CHECK(ok(r.open()));
  McapRecord rec;
  while (r.next(&rec) && rec.opcode != kOpMessage) {
  }
  std::uint8_t small[8];
  CHECK(r.read_message_data(rec.message, Span<std::uint8_t>(small, sizeof small)).status() ==
        Status::kBufferTooSmall);
}

TEST(McapReader, AFileSourceReadsByPread) {
  const McapBytes file = small_walk();
  char path[] = "/tmp/hybridloc_mcap_reader_XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  close(fd);
  CHECK(test::write_file(path, file));
  FileByteSource src;
  CHECK(ok(src.open(path)));
  CHECK(src.size() == file.size());
  McapReader r(src);
  CHECK(ok(r.open()));
  McapRecord rec;
  while (r.next(&rec)) {
  }
  CHECK(r.end() == McapReadEnd::kComplete);
  LONGS_EQUAL(7, r.messages_read());
  src.close();
  unlink(path);
  FileByteSource missing;
  CHECK(missing.open("/nonexistent/walk.mcap") == Status::kDeviceUnavailable);
  LONGS_EQUAL(ENOENT, missing.error_number());
  FileByteSource dir;
  CHECK(dir.open("/tmp") == Status::kIoError);
  // A FIFO nobody writes: refused at once, not waited on.
  const std::string fifo = std::string(path) + ".fifo";
  CHECK(mkfifo(fifo.c_str(), 0600) == 0);
  FileByteSource pipe;
  CHECK(pipe.open(fifo.c_str()) == Status::kIoError);
  unlink(fifo.c_str());
}

TEST_GROUP(CdrReader){};

TEST(CdrReader, RefusesOtherEncapsulations) {
  const std::uint8_t big_endian[] = {0x00, 0x00, 0x00, 0x00, 1, 2, 3, 4};
  CdrReader r(Span<const std::uint8_t>(big_endian, sizeof big_endian));
  CHECK(r.status() == Status::kProtocolError);
  LONGS_EQUAL(0, r.get_u32());
  const std::uint8_t short_header[] = {0x00, 0x01};
  CdrReader r2(Span<const std::uint8_t>(short_header, sizeof short_header));
  CHECK(r2.status() == Status::kParseError);
}

TEST(CdrReader, AlignsFromTheByteAfterTheHeader) {
  // u8, then a f64 at body offset 8; a string then u32.
  std::uint8_t b[4 + 8 + 8 + 4 + 3 + 1 + 4] = {0x00, 0x01, 0x00, 0x00, 7};
  const double v = 2.5;
  std::memcpy(b + 4 + 8, &v, 8);
  b[20] = 3;  // string length 3 at body offset 16
  b[24] = 'a';
  b[25] = 'b';
  b[26] = 0;
  b[28] = 9;  // u32 at body offset 24
  CdrReader r(Span<const std::uint8_t>(b, sizeof b));
  LONGS_EQUAL(7, r.get_u8());
  DOUBLES_EQUAL(2.5, r.get_f64(), 0.0);
  const Span<const char> s = r.get_string();
  CHECK(cdr_string_equals(s, "ab"));
  LONGS_EQUAL(9, r.get_u32());
  CHECK(ok(r.status()));
  LONGS_EQUAL(0, r.get_u32());  // past the end: the error sticks
  CHECK(r.status() == Status::kParseError);
}

TEST(CdrReader, AStringWithoutItsZeroIsRefused) {
  const std::uint8_t b[] = {0x00, 0x01, 0x00, 0x00, 2, 0, 0, 0, 'a', 'b'};
  CdrReader r(Span<const std::uint8_t>(b, sizeof b));
  (void)r.get_string();
  CHECK(r.status() == Status::kProtocolError);
}

TEST(CdrReader, EveryCutMessageIsRefusedWithoutACrash) {
  test::TestFeature f;
  f.descriptor = {1.0f, 2.0f};
  const McapBytes msgs[] = {
      test::cdr_laser_scan(5, std::vector<float>(1440, 1.0f)),
      test::cdr_odometry(5, 1.0, 2.0, 0.3),
      test::cdr_joint_state(5, 0.1, 0.2),
      test::cdr_view_features(5, "n", 1, 2, 0.1, 0.2, 2, {f, f, f}),
      test::cdr_node_mark(5, "n", 1, 2),
      test::cdr_image(5, "stereo_left_optical", 4, 3, std::vector<std::uint8_t>(12, 9)),
      test::cdr_camera_info(5, "stereo_right_optical", 4, 3, 100.0, 2.0, 1.5, 0.12),
  };
  for (std::size_t k = 0; k < 7; ++k) {
    const McapBytes& m = msgs[k];
    for (std::size_t cut = 0; cut <= m.size(); ++cut) {
      const Span<const std::uint8_t> data(m.data(), cut);
      Status s = Status::kOk;
      switch (k) {
        case 0: {
          CdrLaserScan x;
          s = decode_laser_scan(data, &x);
          break;
        }
        case 1: {
          CdrOdometryPose x;
          s = decode_odometry_pose(data, &x);
          break;
        }
        case 2: {
          CdrJointState x;
          s = decode_joint_state(data, &x);
          break;
        }
        case 3: {
          CdrViewFeatures x;
          s = decode_view_features(data, &x);
          break;
        }
        case 4: {
          CdrNodeMark x;
          s = decode_node_mark(data, &x);
          break;
        }
        case 5: {
          CdrImage x;
          s = decode_image(data, &x);
          if (cut == m.size()) {
            LONGS_EQUAL(4, x.width);
            LONGS_EQUAL(12, x.data.size());
            CHECK(cdr_string_equals(x.encoding, "mono8"));
          }
          break;
        }
        default: {
          CdrCameraInfo x;
          s = decode_camera_info(data, &x);
          if (cut == m.size()) {
            DOUBLES_EQUAL(100.0, x.k[0], 0.0);
            DOUBLES_EQUAL(-12.0, x.p[3], 1e-12);
            LONGS_EQUAL(0, x.d.size());
          }
          break;
        }
      }
      if (cut == m.size()) {
        CHECK(ok(s));
      } else if (ok(s) && cut + 8 <= m.size()) {
        // Only trailing padding may be missing.
        char what[96];
        std::snprintf(what, sizeof what, "message %zu cut at %zu of %zu decoded", k, cut, m.size());
        FAIL(what);
      }
    }
  }
}

TEST(CdrReader, CountsThatDisagreeAreRefused) {
  // ViewFeatures whose descriptors do not match features * descriptor_dim.
  test::TestFeature f;
  f.descriptor = {1.0f};
  McapBytes m = test::cdr_view_features(5, "n", 0, 0, 0.0, 0.0, 1, {f, f});
  CdrViewFeatures v;
  CHECK(ok(decode_view_features(Span<const std::uint8_t>(m.data(), m.size()), &v)));
  // descriptor_dim 1 -> 2 (it follows the tilt double): 2 features * 2 != 2 descriptors.
  // Body offsets: stamp 0-7, frame "base_link" 8-21, node "n" 24-29, station 32, view 36, pan 40, tilt 48,
  // descriptor_dim 56; plus the 4-byte encapsulation header.
  const std::size_t dim_at = 4 + 56;
  LONGS_EQUAL(1, m[dim_at]);
  m[dim_at] = 2;
  CHECK(decode_view_features(Span<const std::uint8_t>(m.data(), m.size()), &v) == Status::kProtocolError);
}
