// CRC-32 (IEEE 802.3, the zlib/PNG one: reflected polynomial 0xEDB88320, initial and final XOR
// 0xFFFFFFFF; CRC32("123456789") = 0xCBF43926), with a 256-entry table computed at compile time.
// Used by the map image (algo/map_image.h) and the MCAP writer (hal/mcap_writer.h).
#pragma once

#include <cstdint>

#include "hybridloc/base/span.h"

namespace hybridloc {

namespace detail {
struct Crc32Table {
  std::uint32_t entry[256] = {};
  constexpr Crc32Table() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? (c >> 1) ^ 0xEDB88320u : c >> 1;
      entry[i] = c;
    }
  }
};
inline constexpr Crc32Table kCrc32Table{};
static_assert(kCrc32Table.entry[1] == 0x77073096u, "CRC-32 table entry 1 of the IEEE polynomial");
}  // namespace detail

// Incremental form: crc32_ieee(a ++ b) == crc32_ieee_update(crc32_ieee(a), b).
inline std::uint32_t crc32_ieee_update(std::uint32_t crc, Span<const std::uint8_t> bytes) {
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (const std::uint8_t b : bytes) c = detail::kCrc32Table.entry[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// CRC of `bytes`.
inline std::uint32_t crc32_ieee(Span<const std::uint8_t> bytes) {
  return crc32_ieee_update(0u, bytes);
}

}  // namespace hybridloc
