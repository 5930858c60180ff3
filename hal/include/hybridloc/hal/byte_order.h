// Little-endian reads and writes over byte buffers: the wire byte order of CANopen,
// SocketCAN records on our targets and SICK LMS2xx telegrams. Callers check the sizes.
#pragma once

#include <cstdint>

namespace hybridloc::hal {

constexpr std::uint16_t get_u16_le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t get_u32_le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
// Reads `size_bytes` (0..4) bytes as an unsigned little-endian value.
constexpr std::uint32_t get_uint_le(const std::uint8_t* p, std::uint8_t size_bytes) {
  std::uint32_t v = 0;
  for (std::uint8_t i = 0; i < size_bytes; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
constexpr void put_u16_le(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u32_le(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
// Writes the low `size_bytes` (0..4) bytes of v, little-endian.
constexpr void put_uint_le(std::uint8_t* p, std::uint32_t v, std::uint8_t size_bytes) {
  for (std::uint8_t i = 0; i < size_bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Sign-extends the low `size_bytes` (1..4) bytes of v (an I8/I16/I24/I32 read as unsigned).
constexpr std::int32_t sign_extend(std::uint32_t v, std::uint8_t size_bytes) {
  if (size_bytes == 0 || size_bytes >= 4) return static_cast<std::int32_t>(v);
  const std::uint32_t sign = 1u << (8 * size_bytes - 1);
  const std::uint32_t mask = (1u << (8 * size_bytes)) - 1u;
  v &= mask;
  return static_cast<std::int32_t>((v ^ sign)) - static_cast<std::int32_t>(sign);
}

}  // namespace hybridloc::hal
