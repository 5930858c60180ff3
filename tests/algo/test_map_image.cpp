// The map image (algo/map_image.h) on the synthetic three-room map: CRC-32 known
// answers, the header's bytes, an exact round trip, zero heap while decoding, and
// every named refusal (truncated, bad magic, wrong version, CRC mismatch, over
// capacity, descriptor dimension, inconsistent counts).
#include "hybridloc/algo/map_image.h"

#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/algo/crc32.h"
#include "support/heap_guard.h"
#include "support/map_compare.h"
#include "support/synthetic_scene.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

Map g_map;  // megabytes: static storage
Map g_decoded;
MapImageDecoder g_decoder;
std::uint8_t g_image[256 * 1024];
std::size_t g_image_bytes = 0;

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void set_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
// The same at byte `at` of a whole image, bounds-checked: a test fails rather than writing past a short
// image. (The explicit return also tells the optimizer that the write is in bounds: without it, GCC 12
// at -O3 saw a path where image_copy() is empty and warned -Wstringop-overflow on the write.)
void set_le32(std::vector<std::uint8_t>* img, std::size_t at, std::uint32_t v) {
  if (at + 4 > img->size()) {
    FAIL("set_le32 past the end of the image");
    return;
  }
  set_le32(img->data() + at, v);
}

// The synthetic map with what it lacks for a full round trip: node poses, regions, edges.
void build_map(Map* map) {
  CHECK(test::build_synthetic_map(map, 42) == Status::kOk);
  const Pose2 poses[3] = {{0.0, 0.0, 0.0}, {6000.0, 0.0, 0.5}, {13000.5, -250.25, -3.0}};
  const Point2 square[4] = {
      {-1000.0f, -1000.0f}, {1000.0f, -1000.0f}, {1000.0f, 1000.0f}, {-1000.0f, 1000.0f}};
  for (std::uint16_t i = 0; i < 3; ++i) {
    CHECK(map->set_node_pose(i, poses[i]) == Status::kOk);
    if (i != 1) CHECK(map->set_node_region(i, Span<const Point2>(square, 4)) == Status::kOk);  // node 1: none
  }
  CHECK(map->add_edge(0, 1, Pose2{6000.0, 0.0, 0.5}) == Status::kOk);
  CHECK(map->add_edge(1, 2, Pose2{7000.125, -250.0, 2.78}) == Status::kOk);
  CHECK(map->finalize() == Status::kOk);
}

std::vector<std::uint8_t> image_copy() {
  return std::vector<std::uint8_t>(g_image, g_image + g_image_bytes);
}

// Table entry of section `id` in `img`: its offset in the file and its size.
std::size_t section_offset(const std::vector<std::uint8_t>& img, MapSection id, std::uint32_t* bytes) {
  const std::uint32_t count = le32(img.data() + 16);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint8_t* t = img.data() + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    if (le32(t) == static_cast<std::uint32_t>(id)) {
      if (bytes != nullptr) *bytes = le32(t + 8);
      return le32(t + 4);
    }
  }
  FAIL("section not in the image");
  return 0;
}

// A new image with the payload of section `id` replaced (sections re-laid, CRCs resealed).
std::vector<std::uint8_t> with_section(const std::vector<std::uint8_t>& img, MapSection id,
                                       const std::vector<std::uint8_t>& payload) {
  const std::uint32_t count = le32(img.data() + 16);
  const std::size_t table_end = kMapImageHeaderBytes + count * kMapImageTableEntryBytes;
  std::vector<std::uint8_t> out(img.begin(), img.begin() + static_cast<long>(table_end));
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint8_t* t = out.data() + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    const std::uint32_t off = le32(t + 4), bytes = le32(t + 8);
    set_le32(t + 4, static_cast<std::uint32_t>(out.size()));
    if (le32(t) == static_cast<std::uint32_t>(id)) {
      set_le32(t + 8, static_cast<std::uint32_t>(payload.size()));
      out.insert(out.end(), payload.begin(), payload.end());
    } else {
      out.insert(out.end(), img.begin() + off, img.begin() + off + bytes);
    }
  }
  set_le32(out.data() + 12, static_cast<std::uint32_t>(out.size()));
  CHECK(seal_map_image(Span<std::uint8_t>(out.data(), out.size())) == Status::kOk);
  return out;
}

// A new image with one more section (id, payload) at the end of the table and the file.
std::vector<std::uint8_t> with_extra_section(const std::vector<std::uint8_t>& img, std::uint32_t id,
                                             const std::vector<std::uint8_t>& payload) {
  const std::uint32_t count = le32(img.data() + 16);
  const std::size_t table_end = kMapImageHeaderBytes + count * kMapImageTableEntryBytes;
  std::vector<std::uint8_t> out(img.begin(), img.begin() + static_cast<long>(table_end));
  out.insert(out.end(), kMapImageTableEntryBytes, 0);
  out.insert(out.end(), img.begin() + static_cast<long>(table_end), img.end());
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint8_t* t = out.data() + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    set_le32(t + 4, le32(t + 4) + static_cast<std::uint32_t>(kMapImageTableEntryBytes));
  }
  std::uint8_t* t = out.data() + table_end;
  set_le32(t, id);
  set_le32(t + 4, static_cast<std::uint32_t>(out.size()));
  set_le32(t + 8, static_cast<std::uint32_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  set_le32(out.data() + 12, static_cast<std::uint32_t>(out.size()));
  set_le32(out.data() + 16, count + 1);
  CHECK(seal_map_image(Span<std::uint8_t>(out.data(), out.size())) == Status::kOk);
  return out;
}

struct Outcome {
  Status status;
  std::string reason;
};

Outcome decode(const std::vector<std::uint8_t>& img) {
  const Status s = g_decoder.decode(Span<const std::uint8_t>(img.data(), img.size()), &g_decoded);
  return Outcome{s, g_decoder.reason()};
}

}  // namespace

TEST_GROUP(Crc32){};

TEST(Crc32, StandardCheckValue) {
  const char* text = "123456789";
  LONGS_EQUAL(0xCBF43926u,
              crc32_ieee(Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text), 9)));
}

TEST(Crc32, EmptyInputIsZeroAndIncrementalEqualsWhole) {
  LONGS_EQUAL(0u, crc32_ieee(Span<const std::uint8_t>()));
  const std::uint8_t bytes[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  const std::uint32_t head = crc32_ieee(Span<const std::uint8_t>(bytes, 4));
  LONGS_EQUAL(0xCBF43926u, crc32_ieee_update(head, Span<const std::uint8_t>(bytes + 4, 5)));
}

TEST_GROUP(MapImage){void setup() override{build_map(&g_map);
CHECK(encode_map_image(g_map, Span<std::uint8_t>(g_image, sizeof g_image), &g_image_bytes) == Status::kOk);
}
}
;

TEST(MapImage, SizeIsHeaderTableAndRecords) {
  // 3 nodes, 4 objects of 30 features each per node, 2 edges, two 4-vertex regions.
  std::size_t scan_points = 0;
  for (std::size_t i = 0; i < 3; ++i) scan_points += g_map.node(i).scan_mm.size();
  const std::size_t expected = 68 + 6 * 16 + (4 + 3 * 48) + (4 + scan_points * 8) + (4 + 8 * 8) +
                               (4 + 12 * 20) + (4 + 360 * (4 * kDescriptorDim + 12)) + (4 + 2 * 28);
  LONGS_EQUAL(expected, g_image_bytes);
  LONGS_EQUAL(expected, map_image_bytes(g_map));
}

TEST(MapImage, HeaderBytesAreLittleEndianAtTheDocumentedPlaces) {
  MEMCMP_EQUAL("HLOCMAP\x1A", g_image, 8);
  BYTES_EQUAL(0x01, g_image[8]);  // format version 1, little-endian
  BYTES_EQUAL(0x00, g_image[9]);
  BYTES_EQUAL(68, g_image[10]);  // header bytes
  LONGS_EQUAL(g_image_bytes, le32(g_image + 12));
  LONGS_EQUAL(6, le32(g_image + 16));
  LONGS_EQUAL(kDescriptorDim, le32(g_image + 20));
  LONGS_EQUAL(kMaxNodes, le32(g_image + 24));
  LONGS_EQUAL(kMaxScanPoints, le32(g_image + 56));
  MEMCMP_EQUAL("NODE", g_image + 68, 4);  // first table entry: id as ASCII
  LONGS_EQUAL(68 + 6 * 16, le32(g_image + 72));
  LONGS_EQUAL(crc32_ieee(Span<const std::uint8_t>(g_image, 64)), le32(g_image + 64));
  // The node section: count 3, then "room0" zero-padded to 16 bytes.
  LONGS_EQUAL(3, le32(g_image + 164));
  MEMCMP_EQUAL("room0\0\0\0\0\0\0\0\0\0\0\0", g_image + 168, 16);
}

TEST(MapImage, DecodedMapEqualsTheEncodedMap) {
  CHECK(g_decoder.decode(Span<const std::uint8_t>(g_image, g_image_bytes), &g_decoded) == Status::kOk);
  STRCMP_EQUAL("", g_decoder.reason());
  STRCMP_EQUAL("", test::map_difference(g_map, g_decoded));
  CHECK(g_decoded.finalized());
  LONGS_EQUAL(3, g_decoder.info().nodes);
  LONGS_EQUAL(12, g_decoder.info().objects);
  LONGS_EQUAL(360, g_decoder.info().features);
  LONGS_EQUAL(2, g_decoder.info().edges);
  LONGS_EQUAL(kMaxMapFeatures, g_decoder.info().built_for.map_features);
  // The decoded map answers like the original: node 2 in node 0's frame through the arcs.
  Pose2 a, b;
  CHECK(g_map.relative_pose(0, 2, &a) == Status::kOk);
  CHECK(g_decoded.relative_pose(0, 2, &b) == Status::kOk);
  DOUBLES_EQUAL(a.x_mm, b.x_mm, 0.0);
  DOUBLES_EQUAL(a.theta_rad, b.theta_rad, 0.0);
  // Encoding the decoded map gives the same bytes.
  static std::uint8_t again[sizeof g_image];
  std::size_t n = 0;
  CHECK(encode_map_image(g_decoded, Span<std::uint8_t>(again, sizeof again), &n) == Status::kOk);
  LONGS_EQUAL(g_image_bytes, n);
  MEMCMP_EQUAL(g_image, again, n);
}

TEST(MapImage, DecodingAllocatesNothing) {
  test::HeapGuard guard;
  const Status s = g_decoder.decode(Span<const std::uint8_t>(g_image, g_image_bytes), &g_decoded);
  const std::size_t allocations = guard.stop();
  CHECK(s == Status::kOk);
  LONGS_EQUAL(0, allocations);
}

TEST(MapImage, EncoderRefusesASmallBuffer) {
  std::size_t n = 123;
  CHECK(encode_map_image(g_map, Span<std::uint8_t>(g_image, 1000), &n) == Status::kBufferTooSmall);
  LONGS_EQUAL(0, n);
}

TEST(MapImage, EveryTruncationIsRefusedByName) {
  const std::vector<std::uint8_t> img = image_copy();
  const std::size_t cuts[] = {0, 5, 9, 40, 67, 68, 100, 164, img.size() / 2, img.size() - 1};
  for (std::size_t cut : cuts) {
    const Outcome o = decode(std::vector<std::uint8_t>(img.begin(), img.begin() + static_cast<long>(cut)));
    CHECK_TEXT(o.status == Status::kParseError, o.reason.c_str());
    CHECK_TEXT(o.reason.find("truncated") != std::string::npos || o.reason == "empty file", o.reason.c_str());
    LONGS_EQUAL(0, g_decoded.node_count());  // left cleared
  }
  STRCMP_EQUAL("truncated header: 40 bytes, the header has 68",
               decode(std::vector<std::uint8_t>(img.begin(), img.begin() + 40)).reason.c_str());
  const std::string last = decode(std::vector<std::uint8_t>(img.begin(), img.end() - 1)).reason;
  STRCMP_EQUAL(("truncated file: " + std::to_string(img.size() - 1) + " bytes, the header says " +
                std::to_string(img.size()))
                   .c_str(),
               last.c_str());
}

TEST(MapImage, BadMagicAndWrongVersionAreNamed) {
  std::vector<std::uint8_t> img = image_copy();
  img[0] = 'X';
  Outcome o = decode(img);
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("bad magic (not a hybridloc map image)", o.reason.c_str());

  img = image_copy();
  img[8] = 2;
  o = decode(img);
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("format version 2, this build reads 1", o.reason.c_str());
}

TEST(MapImage, AFlippedByteAnywhereIsRefused) {
  const std::vector<std::uint8_t> good = image_copy();
  // One flip in each part: header, table, and each section.
  std::uint32_t bytes = 0;
  const std::size_t feat = section_offset(good, MapSection::kFeatures, &bytes);
  std::vector<std::uint8_t> img = good;
  img[feat + bytes / 2] ^= 0x10;
  Outcome o = decode(img);
  CHECK(o.status == Status::kCrcError);
  STRCMP_EQUAL("section 'features' CRC mismatch", o.reason.c_str());

  img = good;
  img[30] ^= 0x01;  // a capacity in the header
  o = decode(img);
  CHECK(o.status == Status::kCrcError);
  STRCMP_EQUAL("header CRC mismatch", o.reason.c_str());

  img = good;
  img[kMapImageHeaderBytes + 16 + 5] ^= 0x80;  // the scans section's offset
  o = decode(img);
  CHECK(o.status == Status::kCrcError);
  STRCMP_EQUAL("section table CRC mismatch", o.reason.c_str());

  // Every byte, flipped on its own, is refused (a step keeps the test short).
  std::size_t refused = 0, tried = 0;
  for (std::size_t i = 0; i < good.size(); i += 97) {
    img = good;
    img[i] ^= 0x04;
    ++tried;
    if (decode(img).status != Status::kOk) ++refused;
  }
  LONGS_EQUAL(tried, refused);
}

TEST(MapImage, ContentsOverThisBuildsCapacityAreRefusedByName) {
  const std::vector<std::uint8_t> good = image_copy();
  // 17 node records (copies of room0), more than kMaxNodes = 16.
  std::uint32_t bytes = 0;
  const std::size_t nodes = section_offset(good, MapSection::kNodes, &bytes);
  std::vector<std::uint8_t> payload(4, 0);
  set_le32(&payload, 0, kMaxNodes + 1);
  for (std::size_t i = 0; i <= kMaxNodes; ++i) {
    payload.insert(payload.end(), good.begin() + static_cast<long>(nodes + 4),
                   good.begin() + static_cast<long>(nodes + 4 + kMapImageNodeRecordBytes));
  }
  Outcome o = decode(with_section(good, MapSection::kNodes, payload));
  CHECK(o.status == Status::kCapacityExceeded);
  STRCMP_EQUAL("17 nodes, capacity 16", o.reason.c_str());

  // One node claiming 2000 scan points.
  std::vector<std::uint8_t> img = good;
  set_le32(&img, nodes + 4 + 40, 2000);
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  o = decode(img);
  CHECK(o.status == Status::kCapacityExceeded);
  STRCMP_EQUAL("node 'room0': 2000 scan points, capacity 1440", o.reason.c_str());
}

TEST(MapImage, AnotherDescriptorDimensionIsRefused) {
  std::vector<std::uint8_t> img = image_copy();
  set_le32(&img, 20, 128);
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  const Outcome o = decode(img);
  CHECK(o.status == Status::kOutOfRange);
  STRCMP_EQUAL("descriptor dimension 128, this build uses 36", o.reason.c_str());
}

TEST(MapImage, InconsistentCountsAreRefused) {
  const std::vector<std::uint8_t> good = image_copy();
  // The first object claims one feature more than the features section holds.
  const std::size_t objects = section_offset(good, MapSection::kObjects, nullptr);
  std::vector<std::uint8_t> img = good;
  img[objects + 4 + 18] = 31;
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  Outcome o = decode(img);
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("objects add up to 361 features, section 'features' has 360", o.reason.c_str());

  // An edge to a node that does not exist.
  const std::size_t edges = section_offset(good, MapSection::kEdges, nullptr);
  img = good;
  img[edges + 4 + 2] = 7;
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  o = decode(img);
  CHECK(o.status == Status::kOutOfRange);
  STRCMP_EQUAL("edge 0: nodes 0 -> 7, the map has 3", o.reason.c_str());

  // A section whose size does not match its record count.
  std::vector<std::uint8_t> payload(4, 0);
  set_le32(&payload, 0, 5);
  o = decode(with_section(good, MapSection::kEdges, payload));
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("section 'edges' is 4 bytes, 5 records need 144", o.reason.c_str());

  // A non-finite scan point is named with its node.
  const std::size_t scans = section_offset(good, MapSection::kScans, nullptr);
  img = good;
  set_le32(&img, scans + 4, 0x7FC00000u);  // NaN
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  o = decode(img);
  CHECK(o.status == Status::kNonFiniteInput);
  STRCMP_EQUAL("node 'room0': input contains NaN or infinity", o.reason.c_str());
  LONGS_EQUAL(0, g_decoded.node_count());
}

TEST(MapImage, RefusalsAreCounted) {
  const std::uint32_t before = g_decoder.refusal_count();
  std::vector<std::uint8_t> img = image_copy();
  img[1] = 0;
  CHECK(decode(img).status != Status::kOk);
  LONGS_EQUAL(before + 1, g_decoder.refusal_count());
  CHECK(decode(image_copy()).status == Status::kOk);
  LONGS_EQUAL(before + 1, g_decoder.refusal_count());
}

TEST(MapImage, AnOptionalSectionOfALaterWriterIsSkippedAndADuplicateIsRefused) {
  const std::vector<std::uint8_t> good = image_copy();
  const std::vector<std::uint8_t> extra = {1, 2, 3, 4, 5, 6, 7};
  Outcome o = decode(with_extra_section(good, 0x41525458u /* "XTRA" */, extra));
  CHECK_TEXT(o.status == Status::kOk, o.reason.c_str());
  LONGS_EQUAL(7, g_decoder.info().section_count);
  STRCMP_EQUAL("", test::map_difference(g_map, g_decoded));

  std::uint32_t bytes = 0;
  const std::size_t edges = section_offset(good, MapSection::kEdges, &bytes);
  const std::vector<std::uint8_t> again(good.begin() + static_cast<long>(edges),
                                        good.begin() + static_cast<long>(edges + bytes));
  o = decode(with_extra_section(good, static_cast<std::uint32_t>(MapSection::kEdges), again));
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("section 'edges' appears twice", o.reason.c_str());
}

TEST(MapImage, TrailingBytesAndACheckWithoutAMapAreHandled) {
  std::vector<std::uint8_t> img = image_copy();
  img.push_back(0);
  const Outcome o = decode(img);
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL(
      ("file is " + std::to_string(img.size()) + " bytes, the header says " + std::to_string(img.size() - 1))
          .c_str(),
      o.reason.c_str());
  // check() validates everything but touches no map.
  CHECK(g_decoder.check(Span<const std::uint8_t>(g_image, g_image_bytes)) == Status::kOk);
  LONGS_EQUAL(360, g_decoder.info().features);
  CHECK(g_decoder.decode(Span<const std::uint8_t>(g_image, g_image_bytes), nullptr) ==
        Status::kInvalidArgument);
}

// Issue 23 item 8: labels reach the service's JSON answers, so a node name or an object label that is
// not UTF-8 is refused at load with a reason (the image's checksums are right: only the label is bad).
TEST(MapImage, ALabelThatIsNotUtf8IsRefusedAtLoad) {
  const std::vector<std::uint8_t> good = image_copy();
  const std::size_t nodes = section_offset(good, MapSection::kNodes, nullptr);
  std::vector<std::uint8_t> img = good;
  img[nodes + 4 + 1] = 0xFF;  // "r\xffom0"
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  Outcome o = decode(img);
  CHECK(o.status == Status::kParseError);
  STRCMP_EQUAL("node 0: name is not UTF-8", o.reason.c_str());

  const std::size_t objects = section_offset(good, MapSection::kObjects, nullptr);
  for (const std::uint8_t* bad : {reinterpret_cast<const std::uint8_t*>("\xc0\xaf"),      // overlong
                                  reinterpret_cast<const std::uint8_t*>("\xed\xa0\x80"),  // surrogate
                                  reinterpret_cast<const std::uint8_t*>("A\xe2\x82")}) {  // cut short
    img = good;
    std::memset(img.data() + objects + 4, 0, kMapImageLabelBytes);
    std::memcpy(img.data() + objects + 4, bad, std::strlen(reinterpret_cast<const char*>(bad)));
    CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
    o = decode(img);
    CHECK(o.status == Status::kParseError);
    STRCMP_EQUAL("object 0: label is not UTF-8", o.reason.c_str());
  }
  // A UTF-8 label loads, and a map builder cannot make a label that is not UTF-8.
  img = good;
  std::memset(img.data() + objects + 4, 0, kMapImageLabelBytes);
  std::memcpy(img.data() + objects + 4, "caf\xc3\xa9", 5);
  CHECK(seal_map_image(Span<std::uint8_t>(img.data(), img.size())) == Status::kOk);
  CHECK(decode(img).status == Status::kOk);
  const Point2 scan[3] = {{0.0f, 0.0f}, {100.0f, 0.0f}, {0.0f, 100.0f}};
  Map& m = g_decoded;
  m.clear();
  CHECK(m.add_node("r\xffom", Span<const Point2>(scan, 3)) == Status::kParseError);
  CHECK(m.add_node("room", Span<const Point2>(scan, 3)) == Status::kOk);
  Feature f;
  f.descriptor.v[0] = 1.0f;
  CHECK(m.add_object(0, "\xed\xa0\x80", Span<const Feature>(&f, 1)) == Status::kParseError);
  CHECK(m.add_object(0, "\xc3\xa9t\xc3\xa9", Span<const Feature>(&f, 1)) == Status::kOk);
}
