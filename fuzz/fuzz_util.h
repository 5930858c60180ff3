// Helpers shared by the libFuzzer targets: a property that does not hold is a crash.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/hal/can_frame.h"

namespace hybridloc::fuzz {

// Traps (libFuzzer reports a crash and saves the input) when `ok` is false.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

// Reads the fuzz input front to back; past the end it yields zeros.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() {  // little-endian; reads sequenced explicitly
    const std::uint8_t lo = u8();
    const std::uint8_t hi = u8();
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::uint32_t u32() {
    const std::uint16_t lo = u16();
    const std::uint16_t hi = u16();
    return static_cast<std::uint32_t>(lo) | (static_cast<std::uint32_t>(hi) << 16);
  }
  const std::uint8_t* take(std::size_t n, std::size_t* got) {
    const std::size_t k = n < remaining() ? n : remaining();
    const std::uint8_t* p = data_ + pos_;
    pos_ += k;
    *got = k;
    return p;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A frame as a driver could receive it: id (2 bytes, 11 bits), flags, dlc 0..8, data.
inline hal::CanFrame frame_from(ByteReader& in) {
  hal::CanFrame f;
  f.id = in.u16() & hal::kCanSffMask;
  const std::uint8_t flags = in.u8();
  f.remote = (flags & 0x01) != 0;
  f.dlc = static_cast<std::uint8_t>(in.u8() % (hal::kCanMaxDataBytes + 1));
  for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = in.u8();
  if (f.remote) {
    for (std::uint8_t& b : f.data) b = 0;
  }
  return f;
}

}  // namespace hybridloc::fuzz
