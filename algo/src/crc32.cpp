// CRC-32 (IEEE) with a 256-entry table computed at compile time. Called by map_image.cpp.
#include "hybridloc/algo/crc32.h"

#include <array>

namespace hybridloc::algo {
namespace {

constexpr std::uint32_t kPolynomialReflected = 0xEDB88320u;

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? (c >> 1) ^ kPolynomialReflected : c >> 1;
    t[i] = c;
  }
  return t;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();
static_assert(kTable[1] == 0x77073096u, "CRC-32 table entry 1 of the IEEE polynomial");

}  // namespace

std::uint32_t crc32_ieee_update(std::uint32_t crc, Span<const std::uint8_t> bytes) {
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) c = kTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t crc32_ieee(Span<const std::uint8_t> bytes) {
  return crc32_ieee_update(0u, bytes);
}

}  // namespace hybridloc::algo
