// The map image: the versioned binary file the robot loads at boot into its static
// algo::Map (docs/map-image.md gives it byte by byte). Pure code: byte spans in and
// out, no file I/O, no heap; explicit little-endian. Called by the firmware's boot,
// by tools/map (hybridloc-map) and by the fuzz target fuzz/fuzz_map_image.cpp.
//
// Layout: a 68-byte header (magic, format version, file size, section count, the
// capacities the file was built for, section-table CRC, header CRC), a section table
// (id, offset, size, CRC-32 per section), then the sections: nodes, scans, regions,
// objects, features, edges.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// "HLOCMAP" and 0x1A (stops a text-mode `type`, like PNG's).
inline constexpr std::uint8_t kMapImageMagic[8] = {'H', 'L', 'O', 'C', 'M', 'A', 'P', 0x1A};
inline constexpr std::uint16_t kMapImageFormatVersion = 1;
inline constexpr std::size_t kMapImageHeaderBytes = 68;
inline constexpr std::size_t kMapImageTableEntryBytes = 16;
// Sections a reader accepts in one file (the six of version 1 and room for optional ones).
inline constexpr std::size_t kMapImageMaxSections = 16;
// Label fields in records (names, object labels): zero-padded, zero-terminated.
inline constexpr std::size_t kMapImageLabelBytes = 16;
// Longest refusal reason, including the terminating zero.
inline constexpr std::size_t kMapImageReasonCapacity = 112;

static_assert(kLabelCapacity <= kMapImageLabelBytes, "a label must fit the image's label field");
static_assert(kMaxNodes <= 65535 && kMaxObjects <= 65535, "node and object indices are 16-bit in the image");
static_assert(kMaxFeaturesPerObject <= 65535, "an object's feature count is 16-bit in the image");
static_assert(kMaxRegionVertices <= kMaxScanPoints, "the decoder reads regions into its scan scratch");

// Record sizes of the version-1 sections (each section: u32 count, then the records).
inline constexpr std::size_t kMapImageNodeRecordBytes = 48;
inline constexpr std::size_t kMapImagePointRecordBytes = 8;
inline constexpr std::size_t kMapImageObjectRecordBytes = 20;
inline constexpr std::size_t kMapImageFeatureRecordBytes = 4 * kDescriptorDim + 12;
inline constexpr std::size_t kMapImageEdgeRecordBytes = 28;

// Section ids: four ASCII characters read as a little-endian u32 ("NODE" -> 0x45444F4E).
enum class MapSection : std::uint32_t {
  kNodes = 0x45444F4Eu,     // "NODE"
  kScans = 0x4E414353u,     // "SCAN"
  kRegions = 0x4E474552u,   // "REGN"
  kObjects = 0x534A424Fu,   // "OBJS"
  kFeatures = 0x54414546u,  // "FEAT"
  kEdges = 0x45474445u,     // "EDGE"
};
// "nodes", "scans", ... for a known id; "unknown" otherwise.
const char* map_section_name(std::uint32_t id);

// The capacities a file was built for (config.h of the build that wrote it).
struct MapImageCapacities {
  std::uint32_t descriptor_dim = 0;
  std::uint32_t nodes = 0;
  std::uint32_t objects = 0;
  std::uint32_t objects_per_node = 0;
  std::uint32_t features_per_object = 0;
  std::uint32_t map_features = 0;
  std::uint32_t edges = 0;
  std::uint32_t label_bytes = 0;
  std::uint32_t region_vertices = 0;
  std::uint32_t scan_points = 0;
};
// This build's capacities (what encode_map_image writes).
MapImageCapacities this_build_map_capacities();

struct MapImageSectionEntry {
  std::uint32_t id = 0;
  std::uint32_t offset = 0;  // from the start of the file
  std::uint32_t bytes = 0;
  std::uint32_t crc32 = 0;
};

// What a check or a decode learned about a file (filled as far as it got).
struct MapImageInfo {
  std::uint16_t format_version = 0;
  std::uint32_t file_bytes = 0;
  MapImageCapacities built_for;
  std::uint32_t section_count = 0;
  MapImageSectionEntry sections[kMapImageMaxSections];
  // Record counts, known after a successful check().
  std::uint32_t nodes = 0;
  std::uint32_t scan_points = 0;
  std::uint32_t region_vertices = 0;
  std::uint32_t objects = 0;
  std::uint32_t features = 0;
  std::uint32_t edges = 0;
};

// Size in bytes of the image of `map`.
std::size_t map_image_bytes(const Map& map);

// Writes the image of `map` into `out`; *written = its size. kBufferTooSmall when `out`
// cannot hold map_image_bytes(map). The map need not be finalized.
Status encode_map_image(const Map& map, Span<std::uint8_t> out, std::size_t* written);

// Recomputes every section's CRC, the table CRC and the header CRC of `image` in place
// (the encoder's last step; tests and the fuzz target use it after editing records).
// kParseError when the header or the table does not describe sections inside `image`.
Status seal_map_image(Span<std::uint8_t> image);

// Reads map images. Holds the scratch buffers a decode needs (one node's scan, one
// object's features: about 52 kB): keep it in static storage, like the Map.
class MapImageDecoder {
 public:
  // Checks the header, the section table, every section's CRC and size, and that the
  // contents fit this build's capacities. Fills info(). Does not touch a map.
  Status check(Span<const std::uint8_t> image);
  // check(), then clears *map, fills it with the file's nodes, objects, features and
  // edges and finalizes it. On failure the map is left cleared.
  Status decode(Span<const std::uint8_t> image, Map* map);

  const MapImageInfo& info() const { return info_; }
  // Why the last check() or decode() refused the file ("bad magic", "section 'nodes'
  // CRC mismatch", "17 nodes, capacity 16"); "" after success. Never null.
  const char* reason() const { return reason_; }
  // Files refused since construction.
  std::uint32_t refusal_count() const { return refusal_count_; }

 private:
  Status refuse(Status s);
  Status check_header(Span<const std::uint8_t> image);
  Status check_sections(Span<const std::uint8_t> image);
  Status check_contents(Span<const std::uint8_t> image);
  // The steps of check_contents(), in order: the record counts against this build's capacities,
  // then the node, object (one record: check_object) and edge records.
  Status check_counts();
  Status check_nodes();
  Status check_objects();
  Status check_object(std::uint32_t i, std::uint32_t* objects_of, std::uint16_t* feature_count);
  Status check_edges();
  Status fill(Span<const std::uint8_t> image, Map* map);

  MapImageInfo info_;
  char reason_[kMapImageReasonCapacity] = {};
  std::uint32_t refusal_count_ = 0;
  // Where each version-1 section starts (payload after its count) once checked.
  const std::uint8_t* nodes_ = nullptr;
  const std::uint8_t* scans_ = nullptr;
  const std::uint8_t* regions_ = nullptr;
  const std::uint8_t* objects_ = nullptr;
  const std::uint8_t* features_ = nullptr;
  const std::uint8_t* edges_ = nullptr;
  Point2 points_[kMaxScanPoints];
  Feature object_features_[kMaxFeaturesPerObject];
};

}  // namespace hybridloc::algo
