// candump text: the `ID#DATA` notation of can-utils (cansend, candump -L) and whole candump log lines
// `(1436509052.249713) can0 123#DEADBEEF`, formatted into and parsed from caller buffers.
//   - 3 hex digits: standard id (<= 7FF); 8 hex digits: extended id, or an error frame when the
//     0x20000000 bit is set (as can-utils prints them);
//   - data: 0..8 bytes as hex pairs (upper case when formatting; either case and '.' separators
//     between bytes are accepted when parsing); `R` is a remote frame, `R5` one asking for 5 bytes;
//   - CAN FD (`##`) is not supported: kParseError.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/hal/can_frame.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal {

struct CandumpRecord {
  std::uint64_t stamp_us = 0;              // time since the Unix epoch, microseconds
  char iface[kCanIfaceNameCapacity] = {};  // zero-terminated interface name, e.g. "can0"
  CanFrame frame;
};

// Writes `123#DEADBEEF` and a terminating zero; returns the length without the zero.
// kBufferTooSmall when `out` cannot hold it, kInvalidArgument for a frame that does not validate.
Result<std::size_t> format_can_frame_text(const CanFrame& frame, Span<char> out);
// Writes `(1436509052.249713) can0 123#DEADBEEF` (no newline) and a terminating zero.
// kCandumpLineCapacity always suffices. kInvalidArgument for an empty or unterminated interface name,
// or one with characters other than printable ASCII (no space).
Result<std::size_t> format_candump_line(const CandumpRecord& record, Span<char> out);

// The text ends at the end of the span or at the first zero byte, whichever comes first; a
// trailing "\n" or "\r\n" is accepted. Anything else that does not fit the notation: kParseError.
Result<CanFrame> parse_can_frame_text(Span<const char> text);
// Exactly: '(' seconds '.' six digits ')' ' ' interface ' ' frame text. Interfaces of more than
// kCanIfaceNameCapacity - 1 characters, or with other than printable ASCII: kParseError.
Result<CandumpRecord> parse_candump_line(Span<const char> line);

}  // namespace hybridloc::hal
