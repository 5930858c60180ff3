// Compressed chunks (ROS 2 bags recorded with zstd or lz4): a walk written by hal::McapWriter is packed
// here into chunks compressed by libzstd / liblz4 (the LZ4 frame format), as `ros2 bag record` stores
// MCAP, and reads back as the same Recording; an unknown compression is named and skipped. Skipped
// where the build has neither library (mapping/CMakeLists.txt).
#include <cstring>
#include <string>
#include <vector>

#ifdef HYBRIDLOC_HAVE_ZSTD
#include <zstd.h>
#endif
#ifdef HYBRIDLOC_HAVE_LZ4
#include <lz4frame.h>
#endif
#include <unistd.h>

#include "hybridloc/base/crc32.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "mapping/mcap_walk_writer.h"
#include "mapping/room_scans.h"
#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;
using hybridloc::test::McapBytes;

namespace {

void put_u32(McapBytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(McapBytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get_u64(const McapBytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}
void put_record(McapBytes& f, std::uint8_t op, const McapBytes& content) {
  f.push_back(op);
  put_u64(f, content.size());
  f.insert(f.end(), content.begin(), content.end());
}

McapBytes compress(const std::string& how, const McapBytes& in) {
  McapBytes out;
#ifdef HYBRIDLOC_HAVE_ZSTD
  if (how == "zstd") {
    out.resize(ZSTD_compressBound(in.size()));
    out.resize(ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3));
  }
#endif
#ifdef HYBRIDLOC_HAVE_LZ4
  if (how == "lz4") {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    out.resize(LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr));
  }
#endif
  if (how == "brotli") out = in;  // a compression nobody here reads
  return out;
}

// The records of an unchunked file (after its Header, up to DataEnd) packed into chunks of about
// `chunk_bytes`, compressed by `how`; then DataEnd, a Footer without summary, the magic.
McapBytes repack(const McapBytes& file, const std::string& how, std::size_t chunk_bytes) {
  std::size_t at = hal::kMcapMagicSize;
  const std::size_t header_end = at + 9 + static_cast<std::size_t>(get_u64(file, at + 1));
  McapBytes out(file.begin(), file.begin() + static_cast<long>(header_end));
  McapBytes inner;
  auto flush = [&]() {
    if (inner.empty()) return;
    const McapBytes packed = compress(how, inner);
    McapBytes chunk;
    put_u64(chunk, 0);
    put_u64(chunk, 0);
    put_u64(chunk, inner.size());
    put_u32(chunk, crc32_ieee(Span<const std::uint8_t>(inner.data(), inner.size())));
    put_u32(chunk, static_cast<std::uint32_t>(how.size()));
    chunk.insert(chunk.end(), how.begin(), how.end());
    put_u64(chunk, packed.size());
    chunk.insert(chunk.end(), packed.begin(), packed.end());
    put_record(out, 0x06, chunk);
    inner.clear();
  };
  for (at = header_end; file[at] != 0x0F;) {
    const std::size_t end = at + 9 + static_cast<std::size_t>(get_u64(file, at + 1));
    inner.insert(inner.end(), file.begin() + static_cast<long>(at), file.begin() + static_cast<long>(end));
    if (inner.size() >= chunk_bytes) flush();
    at = end;
  }
  flush();
  McapBytes zero4(4, 0);
  put_record(out, 0x0F, zero4);
  put_record(out, 0x02, McapBytes(20, 0));
  out.insert(out.end(), hal::kMcapMagic, hal::kMcapMagic + hal::kMcapMagicSize);
  return out;
}

McapBytes small_walk() {
  test::McapWalkWriter w;
  const test::Box room{0.0, 0.0, 5000.0, 4000.0};
  std::uint64_t t = 1000000000ull;
  const algo::Pose2 poses[] = {{1000, 1000, 0.0}, {1500, 1200, 0.1}, {2000, 1500, 0.2}, {2500, 1500, 0.0}};
  const std::vector<std::uint8_t> image(6 * 4, 9);
  for (const algo::Pose2& p : poses) {
    std::vector<std::pair<double, double>> pts;
    for (const algo::Point2& q : test::scan_at(p, room)) pts.push_back({q.x_mm, q.y_mm});
    w.scan(t, p.x_mm, p.y_mm, p.theta_rad, pts);
    test::TestFeature f;
    f.u_px = 3.0f;
    f.v_px = 2.0f;
    const std::uint32_t station = p.x_mm == 1000 || p.x_mm == 2000 ? 0 : 1;
    w.view(t + 1, p.x_mm < 2000 ? "a" : "b", station, 0, 0.0, 0.0, {f, f}, &image, 6, 4);
    w.mark(t + 2, p.x_mm < 2000 ? "a" : "b", station, 1, t);
    t += 100000000ull;
  }
  return w.close();
}

struct TempMcap {
  explicit TempMcap(const McapBytes& bytes)
      : path("/tmp/hybridloc_mcap_compressed_" + std::to_string(getpid()) + ".mcap") {
    CHECK(test::write_file(path, bytes));
  }
  ~TempMcap() { unlink(path.c_str()); }
  std::string path;
};

[[maybe_unused]] void check_reads_like_the_plain_file(
    const std::string& how) {  // unused without zstd and lz4
  const McapBytes plain = small_walk();
  Recording expected;
  McapRecordingInfo expected_info;
  std::string error;
  {
    const TempMcap f(plain);
    CHECK(read_mcap_recording(f.path, McapReadOptions(), &expected, &expected_info, &error));
  }
  const TempMcap f(repack(plain, how, 4000));
  Recording rec;
  McapRecordingInfo info;
  const bool read = read_mcap_recording(f.path, McapReadOptions(), &rec, &info, &error);
  CHECK_TRUE_TEXT(read, error.c_str());
  CHECK(info.complete);
  CHECK(info.compressed_chunks_read > 1);
  LONGS_EQUAL(0, info.compressed_chunks_skipped);
  CHECK(info.messages == expected_info.messages);
  LONGS_EQUAL(expected.scans.size(), rec.scans.size());
  LONGS_EQUAL(expected.nodes.size(), rec.nodes.size());
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    LONGS_EQUAL(expected.scans[k].points_mm.size(), rec.scans[k].points_mm.size());
    DOUBLES_EQUAL(expected.scans[k].odometry.x_mm, rec.scans[k].odometry.x_mm, 0.0);
  }
  LONGS_EQUAL(expected.nodes[1].views.size(), rec.nodes[1].views.size());
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  const bool image = read_mcap_view_image(f.path, "b", 1, &width, &height, &pixels, &error);
  CHECK_TRUE_TEXT(image, error.c_str());
  LONGS_EQUAL(6, width);
  LONGS_EQUAL(24, pixels.size());
  LONGS_EQUAL(9, pixels[23]);
}

}  // namespace

TEST_GROUP(McapCompressed){};

TEST(McapCompressed, ZstdChunksReadAsThePlainFile) {
#ifdef HYBRIDLOC_HAVE_ZSTD
  check_reads_like_the_plain_file("zstd");
#else
  HYBRIDLOC_SKIP_TEST("built without libzstd");
#endif
}

TEST(McapCompressed, Lz4ChunksReadAsThePlainFile) {
#ifdef HYBRIDLOC_HAVE_LZ4
  check_reads_like_the_plain_file("lz4");
#else
  HYBRIDLOC_SKIP_TEST("built without liblz4");
#endif
}

TEST(McapCompressed, AnUnknownCompressionIsNamedAndSkipped) {
  const TempMcap f(repack(small_walk(), "brotli", 1 << 20));
  McapRecordingInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_mcap_info(f.path, &info, &error), error.c_str());
  LONGS_EQUAL(1, info.compressed_chunks_skipped);
  LONGS_EQUAL(0, info.messages);
  LONGS_EQUAL(0, info.nodes);
}
