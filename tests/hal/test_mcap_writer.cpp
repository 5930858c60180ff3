#include "hybridloc/base/crc32.h"
#include "hybridloc/hal/mcap_writer.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/algo/crc32.h"
#include "hybridloc/hal/ros2_cdr.h"
#include "support/heap_guard.h"
#include "support/run_tool.h"
#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

using Bytes = std::vector<std::uint8_t>;

void append(Bytes& b, std::initializer_list<std::uint8_t> v) {
  b.insert(b.end(), v.begin(), v.end());
}
void append_u16(Bytes& b, std::uint16_t v) {
  append(b, {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8)});
}
void append_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void append_u64(Bytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::uint32_t reference_crc(const std::uint8_t* p, std::size_t n) {
  return algo::crc32_ieee(Span<const std::uint8_t>(p, n));
}

// The bytes the sink received since `*seen`, then moves `*seen` to the end.
Bytes take_new(const MemoryByteSink& sink, std::size_t* seen) {
  const Bytes b(sink.bytes().data() + *seen, sink.bytes().data() + sink.size());
  *seen = sink.size();
  return b;
}

void check_bytes(const Bytes& expected, const Bytes& actual) {
  LONGS_EQUAL(expected.size(), actual.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] != actual[i]) {
      char what[64];
      std::snprintf(what, sizeof what, "byte %zu: expected %02X, got %02X", i, expected[i], actual[i]);
      FAIL(what);
    }
  }
}

std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// A reader for the tests: walks the records from the leading magic to the trailing one, checks that
// every length stays inside the file, the data section CRC, the summary CRC and the footer's offsets.
struct WalkResult {
  bool valid = false;
  std::string error;
  std::size_t messages = 0;
  std::size_t schemas = 0;
  std::size_t channels = 0;
  std::uint64_t statistics_messages = 0;
  bool footer = false;
};

WalkResult walk(const std::uint8_t* file, std::size_t size) {
  WalkResult r;
  if (size < 2 * kMcapMagicSize || std::memcmp(file, kMcapMagic, kMcapMagicSize) != 0) {
    r.error = "leading magic";
    return r;
  }
  std::size_t at = kMcapMagicSize;
  std::uint64_t summary_start_seen = 0;
  while (at + kMcapRecordHeaderSize <= size) {
    const std::uint8_t opcode = file[at];
    const std::uint64_t length = get_u64(file + at + 1);
    const std::size_t content = at + kMcapRecordHeaderSize;
    if (length > size - content) {
      r.error = "record past the end at " + std::to_string(at);
      return r;
    }
    const std::uint8_t* c = file + content;
    if (opcode == 0x05) ++r.messages;
    if (opcode == 0x03) ++r.schemas;
    if (opcode == 0x04) ++r.channels;
    if (opcode == 0x0F) {
      if (length != 4 || get_u32(c) != reference_crc(file, at)) {
        r.error = "data section CRC";
        return r;
      }
      summary_start_seen = content + length;
    }
    if (opcode == 0x0B) r.statistics_messages = get_u64(c);
    if (opcode == 0x02) {
      if (length != 20 || get_u64(c) != summary_start_seen) {
        r.error = "footer";
        return r;
      }
      const std::uint64_t summary_start = get_u64(c);
      const std::size_t crc_end = content + 16;
      if (get_u32(c + 16) != reference_crc(file + summary_start, crc_end - summary_start)) {
        r.error = "summary CRC";
        return r;
      }
      r.footer = true;
      at = content + length;
      break;
    }
    at = content + length;
  }
  if (!r.footer) {
    r.error = "no footer";
    return r;
  }
  if (size - at != kMcapMagicSize || std::memcmp(file + at, kMcapMagic, kMcapMagicSize) != 0) {
    r.error = "trailing magic";
    return r;
  }
  r.valid = true;
  return r;
}

Span<const std::uint8_t> text_bytes(const char* s) {
  return Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s));
}

// A small ROS 2 recording: two schemas, /scan and /odom, 5 scans and 3 odometry messages.
void write_ros2_file(McapWriter& w) {
  CHECK(ok(w.open("ros2", "hybridloc-test")));
  CHECK(ok(w.add_schema(1, kRos2LaserScanSchemaName, "ros2msg", text_bytes(kRos2LaserScanSchema))));
  CHECK(ok(w.add_schema(2, kRos2OdometrySchemaName, "ros2msg", text_bytes(kRos2OdometrySchema))));
  const McapMetadataEntry qos[1] = {{"offered_qos_profiles", ""}};
  CHECK(ok(w.add_channel(1, 1, "/scan", "cdr", qos)));
  CHECK(ok(w.add_channel(2, 2, "/odom", "cdr", qos)));
  static std::uint8_t buf[kCdrLaserScanMaxSize];
  float ranges[361];
  for (int i = 0; i < 361; ++i) ranges[i] = 1.0f + 0.0078125f * static_cast<float>(i);  // exact in float
  const float intensities[3] = {10.0f, 20.0f, 30.0f};
  std::uint32_t scan_seq = 0;
  std::uint32_t odom_seq = 0;
  for (int k = 0; k < 5; ++k) {
    const std::uint64_t t_ns = 1000000000ull + static_cast<std::uint64_t>(k) * 200000000ull;
    Ros2LaserScan scan;
    scan.header.stamp.sec = static_cast<std::int32_t>(t_ns / 1000000000ull);
    scan.header.stamp.nanosec = static_cast<std::uint32_t>(t_ns % 1000000000ull);
    scan.header.frame_id = "laser";
    scan.angle_min_rad = -2.8125f;
    scan.angle_max_rad = 2.8125f;
    scan.angle_increment_rad = 0.015625f;
    scan.time_increment_s = 0.000244140625f;
    scan.scan_time_s = 0.125f;
    scan.range_min_m = 0.5f;
    scan.range_max_m = 80.0f;
    scan.ranges_m = Span<const float>(ranges, 361);
    scan.intensities = intensities;
    const Result<std::size_t> n = encode_laser_scan(scan, buf);
    CHECK(n.ok());
    CHECK(ok(w.write_message(1, scan_seq++, t_ns, t_ns, Span<const std::uint8_t>(buf, n.value()))));
    if (k % 2 == 0) {
      Ros2Odometry odom;
      odom.header = scan.header;
      odom.header.frame_id = "odom";
      odom.child_frame_id = "base_link";
      odom.position_m[0] = 0.5 + 0.1 * k;
      odom.position_m[1] = -2.0;
      odom.position_m[2] = 0.25;
      odom.orientation_xyzw[2] = 0.6;
      odom.orientation_xyzw[3] = 0.8;
      odom.pose_covariance[0] = 0.01;
      odom.pose_covariance[35] = 0.02;
      odom.linear_mps[0] = 0.3;
      odom.angular_radps[2] = -0.125;
      odom.twist_covariance[0] = 0.5;
      odom.twist_covariance[35] = 0.75;
      const Result<std::size_t> m = encode_odometry(odom, buf);
      CHECK(m.ok());
      CHECK(ok(w.write_message(2, odom_seq++, t_ns, t_ns, Span<const std::uint8_t>(buf, m.value()))));
    }
  }
  CHECK(ok(w.close()));
}

// One message of every type the recorder writes, each on its own channel (schemas 1..7).
void write_all_types_file(McapWriter& w) {
  CHECK(ok(w.open("ros2", "hybridloc-test")));
  const struct {
    const char* name;
    const char* text;
    const char* topic;
  } types[] = {
      {kRos2LaserScanSchemaName, kRos2LaserScanSchema, "/scan"},
      {kRos2OdometrySchemaName, kRos2OdometrySchema, "/odom"},
      {kRos2ImageSchemaName, kRos2ImageSchema, "/stereo/left/image_rect"},
      {kRos2CameraInfoSchemaName, kRos2CameraInfoSchema, "/stereo/right/camera_info"},
      {kRos2JointStateSchemaName, kRos2JointStateSchema, "/pan_tilt/joint_states"},
      {kHybridlocViewFeaturesSchemaName, kHybridlocViewFeaturesSchema, "/hybridloc/features"},
      {kHybridlocNodeMarkSchemaName, kHybridlocNodeMarkSchema, "/hybridloc/node"},
  };
  for (std::uint16_t i = 0; i < 7; ++i) {
    const std::uint16_t id = static_cast<std::uint16_t>(i + 1);
    CHECK(ok(w.add_schema(id, types[i].name, "ros2msg", text_bytes(types[i].text))));
    CHECK(ok(w.add_channel(id, id, types[i].topic, "cdr")));
  }
  static std::uint8_t buf[64 * 1024];
  Ros2Header header;
  header.stamp.sec = 7;
  header.stamp.nanosec = 500;
  header.frame_id = "base_link";
  const auto put = [&](std::uint16_t channel, const Result<std::size_t>& n) {
    CHECK_TEXT(n.ok(), status_message(n.status()));
    const std::uint64_t t_ns = 7000000500ull + channel;
    CHECK(ok(w.write_message(channel, 0, t_ns, t_ns, Span<const std::uint8_t>(buf, n.value()))));
  };

  // /scan from merged points: bearing +pi at 1.5 m (bin 0), bearing 0 at 1 m (bin 720).
  MergedPoint points[2];
  points[0].x_mm = -1500.0f;
  points[1].x_mm = 1000.0f;
  static float ranges[kScanBins];
  CHECK(ok(scan_points_to_ranges(points, ranges)));
  Ros2LaserScan scan;
  scan.header = header;
  scan.angle_min_rad = static_cast<float>(kScanAngleMinRad);
  scan.angle_max_rad = static_cast<float>(kScanAngleMinRad + (kScanBins - 1) * kScanAngleIncrementRad);
  scan.angle_increment_rad = static_cast<float>(kScanAngleIncrementRad);
  scan.range_max_m = 8.25f;
  scan.ranges_m = ranges;
  put(1, encode_laser_scan(scan, buf));

  Ros2Odometry odom;
  odom.header = header;
  odom.header.frame_id = "odom";
  odom.child_frame_id = "base_link";
  odom.position_m[0] = 1.25;
  odom.pose_covariance[0] = -1.0;
  put(2, encode_odometry(odom, buf));

  std::uint8_t pixels[12];
  for (std::uint8_t i = 0; i < 12; ++i) pixels[i] = static_cast<std::uint8_t>(i * 20);
  Ros2Image image;
  image.header = header;
  image.header.frame_id = "stereo_left_optical";
  image.height = 3;
  image.width = 4;
  image.step = 4;
  image.data = pixels;
  put(3, encode_image(image, buf));

  Ros2CameraInfo info;
  info.header = header;
  info.header.frame_id = "stereo_right_optical";
  info.height = 3;
  info.width = 4;
  const double k[9] = {500.0, 0.0, 2.0, 0.0, 500.0, 1.5, 0.0, 0.0, 1.0};
  for (int i = 0; i < 9; ++i) info.k[i] = k[i];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) info.p[4 * r + c] = k[3 * r + c];
  }
  info.p[3] = -60.0;  // -f * B, B = 0.12 m
  put(4, encode_camera_info(info, buf));

  const char* const names[2] = {"pan", "tilt"};
  const double position[2] = {0.5, -0.25};
  Ros2JointState joints;
  joints.header = header;
  joints.names = names;
  joints.position = position;
  put(5, encode_joint_state(joints, buf));

  const float u[3] = {10.5f, 20.0f, 30.25f};
  const float v[3] = {1.0f, 2.0f, 3.0f};
  const float strength[3] = {0.5f, 0.25f, 0.125f};
  const double xyz[9] = {1.0, 2.0, 0.5, 3.0, -1.0, 0.75, 4.0, 0.0, 1.25};
  static float descriptors[3 * 36];
  for (std::size_t i = 0; i < 3 * 36; ++i) descriptors[i] = 0.0078125f * static_cast<float>(i);
  HybridlocViewFeatures features;
  features.header = header;
  features.node = "kitchen";
  features.station = 1;
  features.view = 2;
  features.pan_rad = 0.5;
  features.tilt_rad = -0.125;
  features.u_px = u;
  features.v_px = v;
  features.strength = strength;
  features.points_m = xyz;
  features.descriptors = descriptors;
  put(6, encode_view_features(features, buf));

  HybridlocNodeMark mark;
  mark.header = header;
  mark.node = "kitchen";
  mark.station = 1;
  mark.views = 8;
  put(7, encode_node_mark(mark, buf));
  CHECK(ok(w.close()));
}

// A sink that fails after `limit` bytes (a full disk).
class LimitedSink final : public ByteSink {
 public:
  explicit LimitedSink(std::size_t limit) : limit_(limit) {}
  Status write(Span<const std::uint8_t> bytes) override {
    if (bytes.size() > limit_ - size_) return Status::kIoError;
    size_ += bytes.size();
    return Status::kOk;
  }

 private:
  std::size_t limit_;
  std::size_t size_ = 0;
};

}  // namespace

TEST_GROUP(McapWriter){};

TEST(McapWriter, Crc32IsZlibs) {
  LONGS_EQUAL(0xCBF43926u, crc32_ieee_update(0, text_bytes("123456789")));
  const Span<const std::uint8_t> all = text_bytes("hybridloc writes MCAP");
  const std::uint32_t split = crc32_ieee_update(crc32_ieee_update(0, all.subspan(0, 7)), all.subspan(7, 100));
  LONGS_EQUAL(algo::crc32_ieee(all), split);
}

TEST(McapWriter, EveryRecordIsByteExact) {
  static std::uint8_t storage[1024];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  std::size_t seen = 0;

  CHECK(ok(w.open("ros2", "hl")));
  Bytes header = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  append(header, {0x01, 14, 0, 0, 0, 0, 0, 0, 0});
  append(header, {4, 0, 0, 0, 'r', 'o', 's', '2', 2, 0, 0, 0, 'h', 'l'});
  check_bytes(header, take_new(sink, &seen));

  const std::uint8_t schema_data[2] = {0xAA, 0xBB};
  CHECK(ok(w.add_schema(1, "T", "e", schema_data)));
  Bytes schema;
  append(schema, {0x03, 18, 0, 0, 0, 0, 0, 0, 0, 0x01, 0x00});
  append(schema, {1, 0, 0, 0, 'T', 1, 0, 0, 0, 'e', 2, 0, 0, 0, 0xAA, 0xBB});
  check_bytes(schema, take_new(sink, &seen));

  const McapMetadataEntry metadata[1] = {{"k", "v"}};
  CHECK(ok(w.add_channel(2, 1, "/s", "cdr", metadata)));
  Bytes channel;
  append(channel, {0x04, 31, 0, 0, 0, 0, 0, 0, 0, 0x02, 0x00, 0x01, 0x00});
  append(channel, {2, 0, 0, 0, '/', 's', 3, 0, 0, 0, 'c', 'd', 'r'});
  append(channel, {10, 0, 0, 0, 1, 0, 0, 0, 'k', 1, 0, 0, 0, 'v'});
  check_bytes(channel, take_new(sink, &seen));

  const std::uint8_t payload[1] = {0xCC};
  CHECK(ok(w.write_message(2, 7, 0x0102030405060708ull, 9, payload)));
  Bytes message;
  append(message, {0x05, 23, 0, 0, 0, 0, 0, 0, 0, 0x02, 0x00, 7, 0, 0, 0});
  append(message, {8, 7, 6, 5, 4, 3, 2, 1, 9, 0, 0, 0, 0, 0, 0, 0, 0xCC});
  check_bytes(message, take_new(sink, &seen));
  LONGS_EQUAL(130, seen);

  CHECK(ok(w.close()));
  Bytes tail;
  append(tail, {0x0F, 4, 0, 0, 0, 0, 0, 0, 0});
  append_u32(tail, reference_crc(storage, 130));
  const std::size_t summary_start = 130 + 13;  // 143
  append(tail, {0x0B, 56, 0, 0, 0, 0, 0, 0, 0});
  append_u64(tail, 1);  // messages
  append_u16(tail, 1);  // schemas
  append_u32(tail, 1);  // channels
  append_u32(tail, 0);  // attachments
  append_u32(tail, 0);  // metadata
  append_u32(tail, 0);  // chunks
  append_u64(tail, 0x0102030405060708ull);
  append_u64(tail, 0x0102030405060708ull);
  append_u32(tail, 10);
  append_u16(tail, 2);
  append_u64(tail, 1);
  const std::size_t summary_offset_start = summary_start + 65;  // 208
  append(tail, {0x0E, 17, 0, 0, 0, 0, 0, 0, 0, 0x0B});
  append_u64(tail, summary_start);
  append_u64(tail, 65);
  append(tail, {0x02, 20, 0, 0, 0, 0, 0, 0, 0});
  append_u64(tail, summary_start);
  append_u64(tail, summary_offset_start);
  Bytes file(storage, storage + 130);
  file.insert(file.end(), tail.begin(), tail.end());
  append_u32(tail, reference_crc(file.data() + summary_start, file.size() - summary_start));
  append(tail, {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  check_bytes(tail, take_new(sink, &seen));
  LONGS_EQUAL(271, seen);
  LONGS_EQUAL(271, w.bytes_written());
  CHECK(w.state() == McapWriterState::kClosed);
}

TEST(McapWriter, RefusesMisuse) {
  static std::uint8_t storage[512];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  CHECK(w.add_channel(1, 0, "/x", "cdr") == Status::kInvalidArgument);  // before open
  CHECK(ok(w.open("", "")));
  CHECK(w.open("", "") == Status::kInvalidArgument);
  CHECK(w.add_schema(0, "T", "e", {}) == Status::kInvalidArgument);
  CHECK(ok(w.add_schema(1, "T", "e", {})));
  CHECK(w.add_schema(1, "U", "e", {}) == Status::kInvalidArgument);
  CHECK(w.add_channel(1, 9, "/x", "cdr") == Status::kInvalidArgument);  // unknown schema
  CHECK(ok(w.add_channel(1, 0, "/x", "cdr")));
  CHECK(w.add_channel(1, 0, "/y", "cdr") == Status::kInvalidArgument);
  CHECK(w.write_message(3, 0, 0, 0, {}) == Status::kInvalidArgument);
  CHECK(ok(w.close()));
  CHECK(w.write_message(1, 0, 0, 0, {}) == Status::kInvalidArgument);
  const WalkResult r = walk(storage, sink.size());
  CHECK_TEXT(r.valid, r.error.c_str());
}

TEST(McapWriter, ChannelCapacityIsNamed) {
  static std::uint8_t storage[8192];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  CHECK(ok(w.open("", "")));
  for (std::size_t i = 0; i < kMcapChannelCapacity; ++i) {
    CHECK(ok(w.add_channel(static_cast<std::uint16_t>(i), 0, "/t", "cdr")));
  }
  CHECK(w.add_channel(999, 0, "/t", "cdr") == Status::kCapacityExceeded);
}

TEST(McapWriter, AFailingSinkStopsTheWriterAtAWholeRecord) {
  LimitedSink sink(200);
  McapWriter w(sink);
  CHECK(ok(w.open("ros2", "hl")));
  const std::uint8_t payload[40] = {};
  CHECK(ok(w.add_channel(1, 0, "/x", "cdr")));
  Status s = Status::kOk;
  int written = 0;
  while (ok(s = w.write_message(1, 0, 0, 0, payload))) ++written;
  CHECK(s == Status::kIoError);
  CHECK(written >= 1);
  CHECK(w.state() == McapWriterState::kFailed);
  CHECK(w.close() == Status::kIoError);
}

TEST(McapWriter, ARos2FileWalksWithItsCrcs) {
  static std::uint8_t storage[64 * 1024];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  write_ros2_file(w);
  const WalkResult r = walk(storage, sink.size());
  CHECK_TEXT(r.valid, r.error.c_str());
  LONGS_EQUAL(8, r.messages);
  LONGS_EQUAL(8, r.statistics_messages);
  LONGS_EQUAL(2, r.schemas);
  LONGS_EQUAL(2, r.channels);
  // A flipped byte in a message breaks the data section CRC.
  storage[200] ^= 0x01;
  const WalkResult bad = walk(storage, sink.size());
  CHECK_FALSE(bad.valid);
  STRCMP_EQUAL("data section CRC", bad.error.c_str());
}

TEST(McapWriter, WritingAndEncodingAllocateNothing) {
  static std::uint8_t storage[64 * 1024];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  test::HeapGuard guard;
  write_ros2_file(w);
  LONGS_EQUAL(0, guard.stop());
  CHECK(w.state() == McapWriterState::kClosed);
}

TEST(McapWriter, TheReferenceReaderReadsOurFile) {
  const std::string dir = std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference";
  if (access((dir + "/node_modules/@mcap/core/package.json").c_str(), R_OK) != 0) {
    HYBRIDLOC_SKIP_TEST("tests/mcap_reference/node_modules absent (npm install --no-audit --no-fund there)");
  }
  if (test::run_tool("node", "--version").exit_code != 0) HYBRIDLOC_SKIP_TEST("node not installed");
  static std::uint8_t storage[64 * 1024];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  write_ros2_file(w);
  char path[] = "/tmp/hybridloc-mcap-XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  CHECK(write(fd, storage, sink.size()) == static_cast<ssize_t>(sink.size()));
  close(fd);
  const test::ToolRun run = test::run_tool("node", dir + "/read.mjs " + path);
  unlink(path);
  LONGS_EQUAL_TEXT(0, run.exit_code, run.output.c_str());
  STRCMP_EQUAL(
      "{\"header\":{\"profile\":\"ros2\",\"library\":\"hybridloc-test\"},\"topics\":["
      "{\"name\":\"/odom\",\"type\":\"nav_msgs/msg/Odometry\",\"schema_encoding\":\"ros2msg\","
      "\"message_encoding\":\"cdr\",\"count\":3},"
      "{\"name\":\"/scan\",\"type\":\"sensor_msgs/msg/LaserScan\",\"schema_encoding\":\"ros2msg\","
      "\"message_encoding\":\"cdr\",\"count\":5}],\"messages\":8,"
      "\"statistics\":{\"messages\":8,\"schemas\":2,\"channels\":2,\"start_ns\":\"1000000000\","
      "\"end_ns\":\"1800000000\"},\"data_end\":true,\"footer\":true,\"done\":true}\n"
      // The first message of each topic as @foxglove/rosmsg2-serialization decodes it with our schema.
      "{\"/"
      "odom\":{\"count\":3,\"identical\":3,\"first\":{\"header\":{\"stamp\":{\"sec\":1,\"nanosec\":0},"
      "\"frame_id\":\"odom\"},"
      "\"child_frame_id\":\"base_link\",\"pose\":{\"pose\":{\"position\":{\"x\":0.5,\"y\":-2,\"z\":0.25},"
      "\"orientation\":{\"x\":0,\"y\":0,\"z\":0.6,\"w\":0.8}},\"covariance\":{\"length\":36,\"first\":0.01,"
      "\"last\":0.02}},\"twist\":{\"twist\":{\"linear\":{\"x\":0.3,\"y\":0,\"z\":0},\"angular\":{\"x\":0,"
      "\"y\":0,\"z\":-0.125}},\"covariance\":{\"length\":36,\"first\":0.5,\"last\":0.75}}}},"
      "\"/"
      "scan\":{\"count\":5,\"identical\":5,\"first\":{\"header\":{\"stamp\":{\"sec\":1,\"nanosec\":0},"
      "\"frame_id\":\"laser\"}"
      ","
      "\"angle_min\":-2.8125,\"angle_max\":2.8125,\"angle_increment\":0.015625,\"time_increment\":0."
      "000244140625,"
      "\"scan_time\":0.125,\"range_min\":0.5,\"range_max\":80,\"ranges\":{\"length\":361,\"first\":1,"
      "\"last\":3.8125},\"intensities\":[10,20,30]}}}\n",
      run.output.c_str());
}

// Every message type of the recorder, read by @mcap/core and decoded by @foxglove/rosmsg2-serialization
// with our schemas; the reference's MessageWriter encodes each decoded message back to our bytes.
TEST(McapWriter, TheReferenceReaderDecodesEveryRecorderMessage) {
  const std::string dir = std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference";
  if (access((dir + "/node_modules/@mcap/core/package.json").c_str(), R_OK) != 0) {
    HYBRIDLOC_SKIP_TEST("tests/mcap_reference/node_modules absent (npm install --no-audit --no-fund there)");
  }
  if (test::run_tool("node", "--version").exit_code != 0) HYBRIDLOC_SKIP_TEST("node not installed");
  static std::uint8_t storage[64 * 1024];
  MemoryByteSink sink(storage);
  McapWriter w(sink);
  write_all_types_file(w);
  char path[] = "/tmp/hybridloc-mcap-XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  CHECK(write(fd, storage, sink.size()) == static_cast<ssize_t>(sink.size()));
  close(fd);
  const test::ToolRun run = test::run_tool("node", dir + "/read.mjs " + path);
  unlink(path);
  LONGS_EQUAL_TEXT(0, run.exit_code, run.output.c_str());
  const std::string& out = run.output;
  const char* expected[] = {
      "\"messages\":7,\"statistics\":{\"messages\":7,\"schemas\":7,\"channels\":7",
      "\"data_end\":true,\"footer\":true,\"done\":true}\n",
      // Each topic: one message, decoded, and re-encoded by the reference to the same bytes.
      "\"/hybridloc/features\":{\"count\":1,\"identical\":1,",
      "\"/hybridloc/node\":{\"count\":1,\"identical\":1,",
      "\"/odom\":{\"count\":1,\"identical\":1,",
      "\"/pan_tilt/joint_states\":{\"count\":1,\"identical\":1,",
      "\"/scan\":{\"count\":1,\"identical\":1,",
      "\"/stereo/left/image_rect\":{\"count\":1,\"identical\":1,",
      "\"/stereo/right/camera_info\":{\"count\":1,\"identical\":1,",
      // Fields of each type.
      "\"header\":{\"stamp\":{\"sec\":7,\"nanosec\":500},\"frame_id\":\"base_link\"},\"node\":\"kitchen\","
      "\"station\":1,\"view\":2,\"pan_rad\":0.5,\"tilt_rad\":-0.125,\"descriptor_dim\":36,"
      "\"u_px\":[10.5,20,30.25],\"v_px\":[1,2,3],\"strength\":[0.5,0.25,0.125],"
      "\"points\":[{\"x\":1,\"y\":2,\"z\":0.5},{\"x\":3,\"y\":-1,\"z\":0.75},{\"x\":4,\"y\":0,\"z\":1.25}],"
      "\"descriptors\":{\"length\":108,\"first\":0,\"last\":0.8359375}",
      "\"node\":\"kitchen\",\"station\":1,\"views\":8}",
      "\"frame_id\":\"odom\"},\"child_frame_id\":\"base_link\",\"pose\":{\"pose\":{\"position\":{\"x\":1.25,",
      "\"covariance\":{\"length\":36,\"first\":-1,\"last\":0}",
      "\"name\":[\"pan\",\"tilt\"],\"position\":[0.5,-0.25],\"velocity\":[],\"effort\":[]}",
      "\"range_max\":8.25,\"ranges\":{\"length\":1440,\"first\":1.5,\"last\":null}",
      "\"frame_id\":\"stereo_left_optical\"},\"height\":3,\"width\":4,\"encoding\":\"mono8\","
      "\"is_bigendian\":0,\"step\":4,\"data\":{\"length\":12,\"first\":0,\"last\":220}}",
      "\"frame_id\":\"stereo_right_optical\"},\"height\":3,\"width\":4,\"distortion_model\":\"plumb_bob\","
      "\"d\":[],\"k\":{\"length\":9,\"first\":500,\"last\":1},\"r\":{\"length\":9,\"first\":1,\"last\":1},"
      "\"p\":{\"length\":12,\"first\":500,\"last\":0},\"binning_x\":0,\"binning_y\":0,"
      "\"roi\":{\"x_offset\":0,\"y_offset\":0,\"height\":0,\"width\":0,\"do_rectify\":false}}",
  };
  for (const char* e : expected)
    CHECK_TEXT(out.find(e) != std::string::npos, (std::string(e) + "\nin\n" + out).c_str());
}

TEST_GROUP(Ros2Cdr){};

TEST(Ros2Cdr, LaserScanIsByteExact) {
  Ros2LaserScan scan;
  scan.header.stamp.sec = 1;
  scan.header.stamp.nanosec = 2;
  scan.header.frame_id = "l";
  scan.angle_min_rad = -1.0f;
  scan.angle_max_rad = 1.0f;
  scan.angle_increment_rad = 0.5f;
  scan.time_increment_s = 0.0f;
  scan.scan_time_s = 0.25f;
  scan.range_min_m = 0.0f;
  scan.range_max_m = 2.0f;
  const float ranges[1] = {1.0f};
  scan.ranges_m = ranges;
  std::uint8_t out[128];
  const Result<std::size_t> n = encode_laser_scan(scan, out);
  CHECK(n.ok());
  Bytes expected = {0x00, 0x01, 0x00, 0x00};
  append(expected, {1, 0, 0, 0, 2, 0, 0, 0});
  append(expected, {2, 0, 0, 0, 'l', 0, 0, 0});            // string "l": length 2, then 2 bytes of padding
  append(expected, {0x00, 0x00, 0x80, 0xBF});              // -1.0f
  append(expected, {0x00, 0x00, 0x80, 0x3F});              // 1.0f
  append(expected, {0x00, 0x00, 0x00, 0x3F});              // 0.5f
  append(expected, {0x00, 0x00, 0x00, 0x00});              // 0
  append(expected, {0x00, 0x00, 0x80, 0x3E});              // 0.25f
  append(expected, {0x00, 0x00, 0x00, 0x00});              // 0
  append(expected, {0x00, 0x00, 0x00, 0x40});              // 2.0f
  append(expected, {1, 0, 0, 0, 0x00, 0x00, 0x80, 0x3F});  // ranges: 1 element
  append(expected, {0, 0, 0, 0});                          // intensities: none
  check_bytes(expected, Bytes(out, out + n.value()));
}

TEST(Ros2Cdr, ADoubleAfterAStringIsEightAlignedAfterTheEncapsulationHeader) {
  Ros2Odometry odom;
  odom.header.stamp.sec = 3;
  odom.header.frame_id = "ab";  // body bytes 8..14: length 3, "ab\0"
  odom.child_frame_id = "c";    // 16..21: length 2, "c\0"
  odom.position_m[0] = 1.5;     // body 24 (file offset 28), not 22 or 32
  odom.orientation_xyzw[3] = 1.0;
  odom.pose_covariance[0] = 0.01;
  odom.pose_covariance[35] = 0.02;
  odom.twist_covariance[35] = 0.03;
  static std::uint8_t out[kCdrOdometryMaxSize];
  const Result<std::size_t> n = encode_odometry(odom, out);
  CHECK(n.ok());
  LONGS_EQUAL(4 + 24 + 8 * (3 + 4 + 36 + 3 + 3 + 36), n.value());
  Bytes start = {0x00, 0x01, 0x00, 0x00, 3, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0, 0};
  append(start, {2, 0, 0, 0, 'c', 0, 0, 0});
  append_u64(start, 0x3FF8000000000000ull);  // 1.5
  check_bytes(start, Bytes(out, out + start.size()));
  double w = 0.0;
  std::memcpy(&w, out + 4 + 24 + 8 * 6, 8);  // orientation.w
  DOUBLES_EQUAL(1.0, w, 0.0);
  double c35 = 0.0;
  std::memcpy(&c35, out + n.value() - 8, 8);  // twist covariance[35], last
  DOUBLES_EQUAL(0.03, c35, 0.0);
}

TEST(Ros2Cdr, RefusesWhatDoesNotFit) {
  Ros2Odometry odom;
  std::uint8_t small[64];
  CHECK(encode_odometry(odom, small).status() == Status::kBufferTooSmall);
  char long_id[kCdrFrameIdCapacity + 2];
  std::memset(long_id, 'x', sizeof long_id - 1);
  long_id[sizeof long_id - 1] = '\0';
  odom.child_frame_id = long_id;
  static std::uint8_t out[kCdrOdometryMaxSize];
  CHECK(encode_odometry(odom, out).status() == Status::kInvalidArgument);
  odom.child_frame_id = long_id + 1;  // exactly the capacity
  CHECK(encode_odometry(odom, out).ok());
}

TEST(Ros2Cdr, SchemasSeparateTheirDependencies) {
  const std::string scan = kRos2LaserScanSchema;
  const std::string sep(80, '=');
  CHECK(scan.find("\n" + sep + "\nMSG: std_msgs/Header\n") != std::string::npos);
  CHECK(scan.find("\n" + sep + "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n") !=
        std::string::npos);
  const std::string odom = kRos2OdometrySchema;
  for (const char* t :
       {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist", "geometry_msgs/Vector3"}) {
    CHECK_TEXT(odom.find(sep + "\nMSG: " + std::string(t) + "\n") != std::string::npos, t);
  }
}
