// UTF-8 validation (RFC 3629): the checks of text that leaves or enters the program (JSON answers and
// requests, the map's labels). Header-only, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hybridloc {

// The length (1 to 4) of the well-formed UTF-8 sequence at p, of at most `available` bytes; 0 when
// the bytes there are not one: a stray continuation byte, 0xC0/0xC1/0xF5..0xFF, an overlong form, a
// surrogate (U+D800..U+DFFF), a code point above U+10FFFF or a sequence cut short.
inline std::size_t utf8_sequence_length(const unsigned char* p, std::size_t available) {
  if (available == 0) return 0;
  const unsigned char b0 = p[0];
  if (b0 < 0x80) return 1;
  std::size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    len = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    len = 3;
    if (b0 == 0xE0) lo = 0xA0;  // overlong below U+0800
    if (b0 == 0xED) hi = 0x9F;  // surrogates
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    len = 4;
    if (b0 == 0xF0) lo = 0x90;  // overlong below U+10000
    if (b0 == 0xF4) hi = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (available < len) return 0;
  if (p[1] < lo || p[1] > hi) return 0;
  for (std::size_t k = 2; k < len; ++k) {
    if (p[k] < 0x80 || p[k] > 0xBF) return 0;
  }
  return len;
}

// True when the n bytes at s are well-formed UTF-8 throughout.
inline bool is_utf8(const char* s, std::size_t n) {
  const auto* p = reinterpret_cast<const unsigned char*>(s);
  std::size_t i = 0;
  while (i < n) {
    const std::size_t len = utf8_sequence_length(p + i, n - i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

}  // namespace hybridloc
