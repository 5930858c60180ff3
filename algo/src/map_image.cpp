// Encoder and decoder of the map image (map_image.h; format in docs/map-image.md).
// Every multi-byte value is written and read byte by byte, little-endian; floats by
// their IEEE-754 bit patterns, so a decoded map is bit-identical to the encoded one.
#include "hybridloc/algo/map_image.h"

#include <cstring>

#include "hybridloc/algo/crc32.h"
#include "hybridloc/base/utf8.h"

namespace hybridloc::algo {
namespace {

// ---- little-endian primitives ----

std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint64_t get_u64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(get_u32(p)) | (static_cast<std::uint64_t>(get_u32(p + 4)) << 32);
}
float get_f32(const std::uint8_t* p) {
  const std::uint32_t bits = get_u32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
double get_f64(const std::uint8_t* p) {
  const std::uint64_t bits = get_u64(p);
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  put_u32(p, bits);
}
void put_f64(std::uint8_t* p, double d) {
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  put_u64(p, bits);
}

// ---- header field offsets (docs/map-image.md) ----
constexpr std::size_t kOffMagic = 0;
constexpr std::size_t kOffVersion = 8;
constexpr std::size_t kOffHeaderBytes = 10;
constexpr std::size_t kOffFileBytes = 12;
constexpr std::size_t kOffSectionCount = 16;
constexpr std::size_t kOffCapacities = 20;  // ten u32
constexpr std::size_t kOffTableCrc = 60;
constexpr std::size_t kOffHeaderCrc = 64;
static_assert(kOffHeaderCrc + 4 == kMapImageHeaderBytes, "the header CRC closes the header");
static_assert(kOffCapacities + 10 * 4 == kOffTableCrc, "ten capacities");

constexpr std::size_t kSectionCount = 6;
constexpr MapSection kSectionOrder[kSectionCount] = {MapSection::kNodes,    MapSection::kScans,
                                                     MapSection::kRegions,  MapSection::kObjects,
                                                     MapSection::kFeatures, MapSection::kEdges};
static_assert(kSectionCount <= kMapImageMaxSections, "version 1's sections fit the table");

// ---- refusal reasons: a tiny formatter into a fixed buffer (no printf in algo) ----
class Reason {
 public:
  explicit Reason(char* buffer) : buf_(buffer) { buf_[0] = '\0'; }
  Reason& s(const char* text) {
    while (text != nullptr && *text != '\0' && n_ + 1 < kMapImageReasonCapacity) buf_[n_++] = *text++;
    buf_[n_] = '\0';
    return *this;
  }
  Reason& u(std::uint64_t v) {
    char digits[24];
    int k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0 && n_ + 1 < kMapImageReasonCapacity) buf_[n_++] = digits[--k];
    buf_[n_] = '\0';
    return *this;
  }
  Reason& section(std::uint32_t id) { return s("section '").s(map_section_name(id)).s("'"); }
  // A label field from the file, printable characters only.
  Reason& label(const Label& l) {
    s("'");
    for (std::size_t i = 0; i < kLabelCapacity && l.text[i] != '\0'; ++i) {
      const char c = l.text[i];
      const char one[2] = {(c >= 0x20 && c < 0x7F) ? c : '?', '\0'};
      s(one);
    }
    return s("'");
  }

 private:
  char* buf_;
  std::size_t n_ = 0;
};

// A label field: non-empty, zero-terminated within the field, zeros after the end, UTF-8,
// shorter than this build's kLabelCapacity (the last is a capacity refusal).
enum class LabelCheck { kOk, kMalformed, kTooLong, kNotUtf8 };
LabelCheck read_label(const std::uint8_t* p, Label* out) {
  std::size_t n = 0;
  while (n < kMapImageLabelBytes && p[n] != 0) ++n;
  if (n == 0 || n == kMapImageLabelBytes) return LabelCheck::kMalformed;
  for (std::size_t i = n; i < kMapImageLabelBytes; ++i) {
    if (p[i] != 0) return LabelCheck::kMalformed;
  }
  if (n >= kLabelCapacity) return LabelCheck::kTooLong;
  if (!is_utf8(reinterpret_cast<const char*>(p), n)) return LabelCheck::kNotUtf8;  // labels reach the answers
  *out = Label();
  std::memcpy(out->text, p, n);
  return LabelCheck::kOk;
}

void put_label(std::uint8_t* p, const Label& l) {
  std::memset(p, 0, kMapImageLabelBytes);
  for (std::size_t i = 0; i < kLabelCapacity && l.text[i] != '\0'; ++i)
    p[i] = static_cast<std::uint8_t>(l.text[i]);
  p[kMapImageLabelBytes - 1] = 0;
}

std::size_t total_scan_points(const Map& map) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < map.node_count(); ++i) n += map.node(i).scan_mm.size();
  return n;
}
std::size_t total_region_vertices(const Map& map) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < map.node_count(); ++i) n += map.node(i).region_mm.size();
  return n;
}

// Payload size of each section of `map`, in kSectionOrder.
void section_sizes(const Map& map, std::size_t* sizes) {
  std::size_t features = 0;
  for (std::size_t i = 0; i < map.object_count(); ++i) features += map.object(i).feature_count;
  sizes[0] = 4 + map.node_count() * kMapImageNodeRecordBytes;
  sizes[1] = 4 + total_scan_points(map) * kMapImagePointRecordBytes;
  sizes[2] = 4 + total_region_vertices(map) * kMapImagePointRecordBytes;
  sizes[3] = 4 + map.object_count() * kMapImageObjectRecordBytes;
  sizes[4] = 4 + features * kMapImageFeatureRecordBytes;
  sizes[5] = 4 + map.edges().size() * kMapImageEdgeRecordBytes;
}

constexpr std::size_t kTableEnd = kMapImageHeaderBytes + kSectionCount * kMapImageTableEntryBytes;

// ---- encoder steps: each writes one part of a zeroed image (CRCs are written by seal_map_image) ----

// Where each section starts: one after the other behind the section table, in kSectionOrder.
void section_offsets(const std::size_t* sizes, std::size_t* offsets) {
  std::size_t at = kTableEnd;
  for (std::size_t i = 0; i < kSectionCount; ++i) {
    offsets[i] = at;
    at += sizes[i];
  }
}

void put_nodes(const Map& map, std::uint8_t* p) {
  put_u32(p, static_cast<std::uint32_t>(map.node_count()));
  p += 4;
  for (std::size_t i = 0; i < map.node_count(); ++i, p += kMapImageNodeRecordBytes) {
    const MapNode& n = map.node(i);
    put_label(p, n.name);
    put_f64(p + 16, n.pose_in_map.x_mm);
    put_f64(p + 24, n.pose_in_map.y_mm);
    put_f64(p + 32, n.pose_in_map.theta_rad);
    put_u32(p + 40, static_cast<std::uint32_t>(n.scan_mm.size()));
    put_u32(p + 44, static_cast<std::uint32_t>(n.region_mm.size()));
  }
}

// Point records of `points` from p on; returns the end.
std::uint8_t* put_points(std::uint8_t* p, Span<const Point2> points) {
  for (const Point2& q : points) {
    put_f32(p, q.x_mm);
    put_f32(p + 4, q.y_mm);
    p += kMapImagePointRecordBytes;
  }
  return p;
}

void put_scans(const Map& map, std::uint8_t* p) {
  put_u32(p, static_cast<std::uint32_t>(total_scan_points(map)));
  p += 4;
  for (std::size_t i = 0; i < map.node_count(); ++i) p = put_points(p, map.node(i).scan_mm.span());
}

void put_regions(const Map& map, std::uint8_t* p) {
  put_u32(p, static_cast<std::uint32_t>(total_region_vertices(map)));
  p += 4;
  for (std::size_t i = 0; i < map.node_count(); ++i) p = put_points(p, map.node(i).region_mm.span());
}

// The object records at p and, in the same order, their feature records at f.
void put_objects_and_features(const Map& map, std::uint8_t* p, std::uint8_t* f, std::size_t feature_count) {
  put_u32(p, static_cast<std::uint32_t>(map.object_count()));
  p += 4;
  put_u32(f, static_cast<std::uint32_t>(feature_count));
  f += 4;
  for (std::size_t i = 0; i < map.object_count(); ++i, p += kMapImageObjectRecordBytes) {
    const MapObject& o = map.object(i);
    put_label(p, o.label);
    put_u16(p + 16, o.node);
    put_u16(p + 18, o.feature_count);
    for (const Feature& feat : map.features_of(i)) {
      for (std::size_t k = 0; k < kDescriptorDim; ++k) put_f32(f + 4 * k, feat.descriptor.v[k]);
      put_f32(f + 4 * kDescriptorDim, feat.position_mm.x_mm);
      put_f32(f + 4 * kDescriptorDim + 4, feat.position_mm.y_mm);
      put_f32(f + 4 * kDescriptorDim + 8, feat.position_mm.z_mm);
      f += kMapImageFeatureRecordBytes;
    }
  }
}

void put_edges(const Map& map, std::uint8_t* p) {
  put_u32(p, static_cast<std::uint32_t>(map.edges().size()));
  p += 4;
  for (const MapEdge& e : map.edges()) {
    put_u16(p, e.from);
    put_u16(p + 2, e.to);
    put_f64(p + 4, e.to_in_from.x_mm);
    put_f64(p + 12, e.to_in_from.y_mm);
    put_f64(p + 20, e.to_in_from.theta_rad);
    p += kMapImageEdgeRecordBytes;
  }
}

// Id, offset and size of every section (their CRCs are written by seal_map_image).
void put_section_table(std::uint8_t* base, const std::size_t* offsets, const std::size_t* sizes) {
  for (std::size_t i = 0; i < kSectionCount; ++i) {
    std::uint8_t* t = base + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    put_u32(t, static_cast<std::uint32_t>(kSectionOrder[i]));
    put_u32(t + 4, static_cast<std::uint32_t>(offsets[i]));
    put_u32(t + 8, static_cast<std::uint32_t>(sizes[i]));
  }
}

// Magic, version, sizes and this build's capacities (the CRCs are written by seal_map_image).
void put_header(std::uint8_t* base, std::size_t total) {
  std::memcpy(base + kOffMagic, kMapImageMagic, sizeof kMapImageMagic);
  put_u16(base + kOffVersion, kMapImageFormatVersion);
  put_u16(base + kOffHeaderBytes, static_cast<std::uint16_t>(kMapImageHeaderBytes));
  put_u32(base + kOffFileBytes, static_cast<std::uint32_t>(total));
  put_u32(base + kOffSectionCount, static_cast<std::uint32_t>(kSectionCount));
  const MapImageCapacities c = this_build_map_capacities();
  const std::uint32_t caps[10] = {c.descriptor_dim,      c.nodes,        c.objects, c.objects_per_node,
                                  c.features_per_object, c.map_features, c.edges,   c.label_bytes,
                                  c.region_vertices,     c.scan_points};
  for (std::size_t i = 0; i < 10; ++i) put_u32(base + kOffCapacities + 4 * i, caps[i]);
}

}  // namespace

const char* map_section_name(std::uint32_t id) {
  switch (static_cast<MapSection>(id)) {
    case MapSection::kNodes:
      return "nodes";
    case MapSection::kScans:
      return "scans";
    case MapSection::kRegions:
      return "regions";
    case MapSection::kObjects:
      return "objects";
    case MapSection::kFeatures:
      return "features";
    case MapSection::kEdges:
      return "edges";
  }
  return "unknown";
}

MapImageCapacities this_build_map_capacities() {
  MapImageCapacities c;
  c.descriptor_dim = static_cast<std::uint32_t>(kDescriptorDim);
  c.nodes = static_cast<std::uint32_t>(kMaxNodes);
  c.objects = static_cast<std::uint32_t>(kMaxObjects);
  c.objects_per_node = static_cast<std::uint32_t>(kMaxObjectsPerNode);
  c.features_per_object = static_cast<std::uint32_t>(kMaxFeaturesPerObject);
  c.map_features = static_cast<std::uint32_t>(kMaxMapFeatures);
  c.edges = static_cast<std::uint32_t>(kMaxEdges);
  c.label_bytes = static_cast<std::uint32_t>(kLabelCapacity);
  c.region_vertices = static_cast<std::uint32_t>(kMaxRegionVertices);
  c.scan_points = static_cast<std::uint32_t>(kMaxScanPoints);
  return c;
}

std::size_t map_image_bytes(const Map& map) {
  std::size_t sizes[kSectionCount];
  section_sizes(map, sizes);
  std::size_t total = kTableEnd;
  for (std::size_t s : sizes) total += s;
  return total;
}

Status encode_map_image(const Map& map, Span<std::uint8_t> out, std::size_t* written) {
  if (written == nullptr) return Status::kInvalidArgument;
  *written = 0;
  const std::size_t total = map_image_bytes(map);
  if (total > 0xFFFFFFFFu) return Status::kCapacityExceeded;
  if (out.size() < total) return Status::kBufferTooSmall;
  std::uint8_t* const base = out.data();
  std::memset(base, 0, total);

  std::size_t sizes[kSectionCount];
  section_sizes(map, sizes);
  std::size_t offsets[kSectionCount];
  section_offsets(sizes, offsets);

  put_nodes(map, base + offsets[0]);
  put_scans(map, base + offsets[1]);
  put_regions(map, base + offsets[2]);
  put_objects_and_features(map, base + offsets[3], base + offsets[4],
                           (sizes[4] - 4) / kMapImageFeatureRecordBytes);
  put_edges(map, base + offsets[5]);
  put_section_table(base, offsets, sizes);
  put_header(base, total);
  HL_TRY(seal_map_image(Span<std::uint8_t>(base, total)));
  *written = total;
  return Status::kOk;
}

Status seal_map_image(Span<std::uint8_t> image) {
  std::uint8_t* const b = image.data();
  const std::size_t n = image.size();
  if (b == nullptr || n < kMapImageHeaderBytes) return Status::kParseError;
  const std::uint32_t sections = get_u32(b + kOffSectionCount);
  if (sections > kMapImageMaxSections) return Status::kParseError;
  const std::size_t table_end = kMapImageHeaderBytes + sections * kMapImageTableEntryBytes;
  if (table_end > n) return Status::kParseError;
  for (std::uint32_t i = 0; i < sections; ++i) {
    std::uint8_t* t = b + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    const std::uint32_t offset = get_u32(t + 4), bytes = get_u32(t + 8);
    if (static_cast<std::uint64_t>(offset) + bytes > n) return Status::kParseError;
    put_u32(t + 12, crc32_ieee(Span<const std::uint8_t>(b + offset, bytes)));
  }
  put_u32(b + kOffTableCrc,
          crc32_ieee(Span<const std::uint8_t>(b + kMapImageHeaderBytes, table_end - kMapImageHeaderBytes)));
  put_u32(b + kOffHeaderCrc, crc32_ieee(Span<const std::uint8_t>(b, kOffHeaderCrc)));
  return Status::kOk;
}

// ---- decoder ----

Status MapImageDecoder::refuse(Status s) {
  ++refusal_count_;
  return s;
}

Status MapImageDecoder::check_header(Span<const std::uint8_t> image) {
  Reason r(reason_);
  const std::uint8_t* b = image.data();
  const std::size_t n = image.size();
  // The magic and the version sit at fixed places in every version: check them first.
  const std::size_t magic_have = n < sizeof kMapImageMagic ? n : sizeof kMapImageMagic;
  if ((magic_have > 0 && std::memcmp(b, kMapImageMagic, magic_have) != 0) || n == 0) {
    r.s(n == 0 ? "empty file" : "bad magic (not a hybridloc map image)");
    return refuse(Status::kParseError);
  }
  if (n < kOffVersion + 2) {
    r.s("truncated header: ").u(n).s(" bytes");
    return refuse(Status::kParseError);
  }
  info_.format_version = get_u16(b + kOffVersion);
  if (info_.format_version != kMapImageFormatVersion) {
    r.s("format version ").u(info_.format_version).s(", this build reads ").u(kMapImageFormatVersion);
    return refuse(Status::kParseError);
  }
  if (n < kMapImageHeaderBytes) {
    r.s("truncated header: ").u(n).s(" bytes, the header has ").u(kMapImageHeaderBytes);
    return refuse(Status::kParseError);
  }
  if (get_u32(b + kOffHeaderCrc) != crc32_ieee(Span<const std::uint8_t>(b, kOffHeaderCrc))) {
    r.s("header CRC mismatch");
    return refuse(Status::kCrcError);
  }
  const std::uint16_t header_bytes = get_u16(b + kOffHeaderBytes);
  if (header_bytes != kMapImageHeaderBytes) {
    r.s("header size ").u(header_bytes).s(", version 1 has ").u(kMapImageHeaderBytes);
    return refuse(Status::kParseError);
  }
  info_.file_bytes = get_u32(b + kOffFileBytes);
  info_.section_count = get_u32(b + kOffSectionCount);
  std::uint32_t caps[10];
  for (std::size_t i = 0; i < 10; ++i) caps[i] = get_u32(b + kOffCapacities + 4 * i);
  info_.built_for = MapImageCapacities{caps[0], caps[1], caps[2], caps[3], caps[4],
                                       caps[5], caps[6], caps[7], caps[8], caps[9]};
  if (n < info_.file_bytes) {
    r.s("truncated file: ").u(n).s(" bytes, the header says ").u(info_.file_bytes);
    return refuse(Status::kParseError);
  }
  if (n > info_.file_bytes) {
    r.s("file is ").u(n).s(" bytes, the header says ").u(info_.file_bytes);
    return refuse(Status::kParseError);
  }
  if (info_.section_count > kMapImageMaxSections) {
    r.s("").u(info_.section_count).s(" sections, a reader takes at most ").u(kMapImageMaxSections);
    return refuse(Status::kCapacityExceeded);
  }
  const std::size_t table_end = kMapImageHeaderBytes + info_.section_count * kMapImageTableEntryBytes;
  if (table_end > n) {
    r.s("truncated section table");
    return refuse(Status::kParseError);
  }
  const Span<const std::uint8_t> table(b + kMapImageHeaderBytes, table_end - kMapImageHeaderBytes);
  if (get_u32(b + kOffTableCrc) != crc32_ieee(table)) {
    r.s("section table CRC mismatch");
    return refuse(Status::kCrcError);
  }
  if (info_.built_for.descriptor_dim != kDescriptorDim) {
    r.s("descriptor dimension ").u(info_.built_for.descriptor_dim).s(", this build uses ").u(kDescriptorDim);
    return refuse(Status::kOutOfRange);
  }
  return Status::kOk;
}

Status MapImageDecoder::check_sections(Span<const std::uint8_t> image) {
  Reason r(reason_);
  const std::uint8_t* b = image.data();
  const std::size_t table_end = kMapImageHeaderBytes + info_.section_count * kMapImageTableEntryBytes;
  const std::uint8_t** payload[kSectionCount] = {&nodes_, &scans_, &regions_, &objects_, &features_, &edges_};
  const std::size_t record_bytes[kSectionCount] = {kMapImageNodeRecordBytes,    kMapImagePointRecordBytes,
                                                   kMapImagePointRecordBytes,   kMapImageObjectRecordBytes,
                                                   kMapImageFeatureRecordBytes, kMapImageEdgeRecordBytes};
  std::uint32_t* counts[kSectionCount] = {&info_.nodes,   &info_.scan_points, &info_.region_vertices,
                                          &info_.objects, &info_.features,    &info_.edges};
  for (std::uint32_t i = 0; i < info_.section_count; ++i) {
    const std::uint8_t* t = b + kMapImageHeaderBytes + i * kMapImageTableEntryBytes;
    MapImageSectionEntry& e = info_.sections[i];
    e = MapImageSectionEntry{get_u32(t), get_u32(t + 4), get_u32(t + 8), get_u32(t + 12)};
    const std::uint64_t end = static_cast<std::uint64_t>(e.offset) + e.bytes;
    if (e.offset < table_end || end > image.size()) {
      r.section(e.id).s(" lies outside the file (offset ").u(e.offset).s(", ").u(e.bytes).s(" bytes)");
      return refuse(Status::kParseError);
    }
    if (crc32_ieee(Span<const std::uint8_t>(b + e.offset, e.bytes)) != e.crc32) {
      r.section(e.id).s(" CRC mismatch");
      return refuse(Status::kCrcError);
    }
    for (std::size_t k = 0; k < kSectionCount; ++k) {
      if (e.id != static_cast<std::uint32_t>(kSectionOrder[k])) continue;
      if (*payload[k] != nullptr) {
        r.section(e.id).s(" appears twice");
        return refuse(Status::kParseError);
      }
      if (e.bytes < 4) {
        r.section(e.id).s(" is ").u(e.bytes).s(" bytes, shorter than its count");
        return refuse(Status::kParseError);
      }
      const std::uint32_t count = get_u32(b + e.offset);
      const std::uint64_t need = 4 + static_cast<std::uint64_t>(count) * record_bytes[k];
      if (need != e.bytes) {
        r.section(e.id).s(" is ").u(e.bytes).s(" bytes, ").u(count).s(" records need ").u(need);
        return refuse(Status::kParseError);
      }
      *counts[k] = count;
      *payload[k] = b + e.offset + 4;
    }
    // Other ids are optional sections of a later writer: CRC-checked above, then skipped.
  }
  for (std::size_t k = 0; k < kSectionCount; ++k) {
    if (*payload[k] == nullptr) {
      r.s("no ").section(static_cast<std::uint32_t>(kSectionOrder[k]));
      return refuse(Status::kParseError);
    }
  }
  return Status::kOk;
}

Status MapImageDecoder::check_contents(Span<const std::uint8_t> image) {
  (void)image;
  HL_TRY(check_counts());
  HL_TRY(check_nodes());
  HL_TRY(check_objects());
  return check_edges();
}

Status MapImageDecoder::check_counts() {
  Reason r(reason_);
  struct Limit {
    std::uint32_t count;
    std::size_t capacity;
    const char* what;
  };
  const Limit limits[] = {{info_.nodes, kMaxNodes, " nodes"},
                          {info_.objects, kMaxObjects, " objects"},
                          {info_.features, kMaxMapFeatures, " features"},
                          {info_.edges, kMaxEdges, " edges"}};
  for (const Limit& l : limits) {
    if (l.count > l.capacity) {
      r.u(l.count).s(l.what).s(", capacity ").u(l.capacity);
      return refuse(Status::kCapacityExceeded);
    }
  }
  if (info_.nodes == 0) {
    r.s("the map has no nodes");
    return refuse(Status::kNoNodes);
  }
  return Status::kOk;
}

Status MapImageDecoder::check_nodes() {
  Reason r(reason_);
  std::uint64_t scan_sum = 0, region_sum = 0;
  for (std::uint32_t i = 0; i < info_.nodes; ++i) {
    const std::uint8_t* p = nodes_ + i * kMapImageNodeRecordBytes;
    Label name;
    const LabelCheck lc = read_label(p, &name);
    if (lc != LabelCheck::kOk) {
      if (lc == LabelCheck::kTooLong) {
        r.s("node ").u(i).s(": name longer than ").u(kLabelCapacity - 1).s(" characters");
        return refuse(Status::kCapacityExceeded);
      }
      r.s("node ").u(i).s(lc == LabelCheck::kNotUtf8 ? ": name is not UTF-8"
                                                     : ": name is not a zero-terminated label");
      return refuse(Status::kParseError);
    }
    const std::uint32_t scan = get_u32(p + 40);
    const std::uint32_t region = get_u32(p + 44);
    if (scan > kMaxScanPoints) {
      r.s("node ").label(name).s(": ").u(scan).s(" scan points, capacity ").u(kMaxScanPoints);
      return refuse(Status::kCapacityExceeded);
    }
    if (region > kMaxRegionVertices) {
      r.s("node ").label(name).s(": ").u(region).s(" region vertices, capacity ").u(kMaxRegionVertices);
      return refuse(Status::kCapacityExceeded);
    }
    scan_sum += scan;
    region_sum += region;
  }
  if (scan_sum != info_.scan_points) {
    r.s("node scans add up to ")
        .u(scan_sum)
        .s(" points, ")
        .section(static_cast<std::uint32_t>(MapSection::kScans))
        .s(" has ")
        .u(info_.scan_points);
    return refuse(Status::kParseError);
  }
  if (region_sum != info_.region_vertices) {
    r.s("node regions add up to ")
        .u(region_sum)
        .s(" vertices, ")
        .section(static_cast<std::uint32_t>(MapSection::kRegions))
        .s(" has ")
        .u(info_.region_vertices);
    return refuse(Status::kParseError);
  }
  return Status::kOk;
}

Status MapImageDecoder::check_objects() {
  Reason r(reason_);
  std::uint64_t feature_sum = 0;
  std::uint32_t objects_of[kMaxNodes] = {};
  for (std::uint32_t i = 0; i < info_.objects; ++i) {
    std::uint16_t count = 0;
    HL_TRY(check_object(i, objects_of, &count));
    feature_sum += count;
  }
  if (feature_sum != info_.features) {
    r.s("objects add up to ")
        .u(feature_sum)
        .s(" features, ")
        .section(static_cast<std::uint32_t>(MapSection::kFeatures))
        .s(" has ")
        .u(info_.features);
    return refuse(Status::kParseError);
  }
  return Status::kOk;
}

Status MapImageDecoder::check_object(std::uint32_t i, std::uint32_t* objects_of,
                                     std::uint16_t* feature_count) {
  Reason r(reason_);
  const std::uint8_t* p = objects_ + i * kMapImageObjectRecordBytes;
  Label label;
  const LabelCheck lc = read_label(p, &label);
  if (lc != LabelCheck::kOk) {
    r.s("object ").u(i).s(lc == LabelCheck::kTooLong   ? ": label too long"
                          : lc == LabelCheck::kNotUtf8 ? ": label is not UTF-8"
                                                       : ": label is not a zero-terminated label");
    return refuse(lc == LabelCheck::kTooLong ? Status::kCapacityExceeded : Status::kParseError);
  }
  const std::uint16_t node = get_u16(p + 16);
  const std::uint16_t count = get_u16(p + 18);
  if (node >= info_.nodes) {
    r.s("object ").u(i).s(" ").label(label).s(": node ").u(node).s(", the map has ").u(info_.nodes);
    return refuse(Status::kOutOfRange);
  }
  if (count > kMaxFeaturesPerObject) {
    r.s("object ")
        .u(i)
        .s(" ")
        .label(label)
        .s(": ")
        .u(count)
        .s(" features, capacity ")
        .u(kMaxFeaturesPerObject);
    return refuse(Status::kCapacityExceeded);
  }
  if (++objects_of[node] > kMaxObjectsPerNode) {
    r.s("node ")
        .u(node)
        .s(": more than ")
        .u(kMaxObjectsPerNode)
        .s(" objects, capacity ")
        .u(kMaxObjectsPerNode);
    return refuse(Status::kCapacityExceeded);
  }
  *feature_count = count;
  return Status::kOk;
}

Status MapImageDecoder::check_edges() {
  Reason r(reason_);
  for (std::uint32_t i = 0; i < info_.edges; ++i) {
    const std::uint8_t* p = edges_ + i * kMapImageEdgeRecordBytes;
    const std::uint16_t from = get_u16(p), to = get_u16(p + 2);
    if (from >= info_.nodes || to >= info_.nodes || from == to) {
      r.s("edge ").u(i).s(": nodes ").u(from).s(" -> ").u(to).s(", the map has ").u(info_.nodes);
      return refuse(Status::kOutOfRange);
    }
  }
  return Status::kOk;
}

Status MapImageDecoder::check(Span<const std::uint8_t> image) {
  info_ = MapImageInfo();
  reason_[0] = '\0';
  nodes_ = scans_ = regions_ = objects_ = features_ = edges_ = nullptr;
  if (image.data() == nullptr && !image.empty()) {
    Reason(reason_).s("no image bytes (null data)");
    return refuse(Status::kInvalidArgument);
  }
  HL_TRY(check_header(image));
  HL_TRY(check_sections(image));
  HL_TRY(check_contents(image));
  reason_[0] = '\0';
  return Status::kOk;
}

Status MapImageDecoder::fill(Span<const std::uint8_t> image, Map* map) {
  (void)image;
  Reason r(reason_);
  const std::uint8_t* scan = scans_;
  const std::uint8_t* region = regions_;
  for (std::uint32_t i = 0; i < info_.nodes; ++i) {
    const std::uint8_t* p = nodes_ + i * kMapImageNodeRecordBytes;
    Label name;
    (void)read_label(p, &name);  // checked
    const Pose2 pose{get_f64(p + 16), get_f64(p + 24), get_f64(p + 32)};
    const std::uint32_t scan_count = get_u32(p + 40);
    const std::uint32_t region_count = get_u32(p + 44);
    for (std::uint32_t k = 0; k < scan_count; ++k, scan += kMapImagePointRecordBytes) {
      points_[k] = Point2{get_f32(scan), get_f32(scan + 4)};
    }
    Status s = map->add_node(name.text, Span<const Point2>(points_, scan_count));
    if (s == Status::kOk) s = map->set_node_pose(static_cast<std::uint16_t>(i), pose);
    if (s == Status::kOk && region_count > 0) {
      for (std::uint32_t k = 0; k < region_count; ++k, region += kMapImagePointRecordBytes) {
        points_[k] = Point2{get_f32(region), get_f32(region + 4)};
      }
      s = map->set_node_region(static_cast<std::uint16_t>(i), Span<const Point2>(points_, region_count));
    }
    if (s != Status::kOk) {
      r.s("node ").label(name).s(": ").s(status_message(s));
      return refuse(s);
    }
  }
  const std::uint8_t* f = features_;
  for (std::uint32_t i = 0; i < info_.objects; ++i) {
    const std::uint8_t* p = objects_ + i * kMapImageObjectRecordBytes;
    Label label;
    (void)read_label(p, &label);  // checked
    const std::uint16_t node = get_u16(p + 16);
    const std::uint16_t count = get_u16(p + 18);
    for (std::uint16_t k = 0; k < count; ++k, f += kMapImageFeatureRecordBytes) {
      Feature& feat = object_features_[k];
      for (std::size_t d = 0; d < kDescriptorDim; ++d) feat.descriptor.v[d] = get_f32(f + 4 * d);
      feat.position_mm = Point3{get_f32(f + 4 * kDescriptorDim), get_f32(f + 4 * kDescriptorDim + 4),
                                get_f32(f + 4 * kDescriptorDim + 8)};
    }
    const Status s = map->add_object(node, label.text, Span<const Feature>(object_features_, count));
    if (s != Status::kOk) {
      r.s("object ").u(i).s(" ").label(label).s(": ").s(status_message(s));
      return refuse(s);
    }
  }
  for (std::uint32_t i = 0; i < info_.edges; ++i) {
    const std::uint8_t* p = edges_ + i * kMapImageEdgeRecordBytes;
    const Status s =
        map->add_edge(get_u16(p), get_u16(p + 2), Pose2{get_f64(p + 4), get_f64(p + 12), get_f64(p + 20)});
    if (s != Status::kOk) {
      r.s("edge ").u(i).s(": ").s(status_message(s));
      return refuse(s);
    }
  }
  const Status s = map->finalize();
  if (s != Status::kOk) {
    r.s("grid images of the node scans: ").s(status_message(s));
    return refuse(s);
  }
  return Status::kOk;
}

Status MapImageDecoder::decode(Span<const std::uint8_t> image, Map* map) {
  if (map == nullptr) return Status::kInvalidArgument;
  map->clear();
  HL_TRY(check(image));
  const Status s = fill(image, map);
  if (s != Status::kOk) map->clear();
  return s;
}

}  // namespace hybridloc::algo
