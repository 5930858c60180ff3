// CRC-32 (IEEE 802.3, the zlib/PNG one: reflected polynomial 0xEDB88320, initial and
// final XOR 0xFFFFFFFF; CRC32("123456789") = 0xCBF43926). Used by the map image
// (map_image.h) for its header, section table and sections.
#pragma once

#include <cstdint>

#include "hybridloc/base/span.h"

namespace hybridloc::algo {

// CRC of `bytes`.
std::uint32_t crc32_ieee(Span<const std::uint8_t> bytes);

// Incremental form: crc32_ieee(a ++ b) == crc32_ieee_update(crc32_ieee(a), b).
std::uint32_t crc32_ieee_update(std::uint32_t crc, Span<const std::uint8_t> bytes);

}  // namespace hybridloc::algo
