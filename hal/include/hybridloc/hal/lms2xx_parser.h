// StreamParser: the incremental LMS2xx byte-stream parser. Feed it byte chunks of any size as they
// come from the serial line; it returns ACK / NAK bytes and whole telegrams whose CRC checks.
//
// Resynchronisation: outside a telegram every byte that does not start `0x02 <address>` is dropped
// (ACK 0x06 and NAK 0x15 are reported instead when parsing the scanner's side). A candidate
// telegram is rejected when its length field is 0 or above kLmsMaxLengthField (bad_length) or its CRC
// does not match (crc_errors); then only its first byte is dropped and every byte after it is scanned
// again, so a valid telegram that starts inside rejected bytes (after garbage, a false start or a
// truncated telegram) is still found. A candidate cut short stays pending until more bytes complete
// it; call end_of_burst() when the line has gone quiet (the driver's inter-byte timeout) to reject it
// (truncated) and rescan what it held. Pure: no clock, no file descriptor, no heap.
//
//   for (;;) { Step s = parser.feed(in); in = in.subspan(s.consumed, in.size()); if (!s.event) break;
//   use(s.event); }
//
// A telegram event points into the parser's buffer: it is valid until the next feed(),
// end_of_burst() or reset().
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/lms2xx.h"

namespace hybridloc::hal::lms2xx {

enum class Direction : std::uint8_t {
  kFromScanner,  // host side: replies from address 0x80, plus ACK / NAK bytes
  kToScanner,    // scanner side (simulator): requests to address 0x00
};

enum class EventKind : std::uint8_t { kNone, kAck, kNak, kTelegram };

struct Event {
  EventKind kind = EventKind::kNone;
  Telegram telegram;                // kTelegram
  std::uint64_t stream_offset = 0;  // offset of its first byte in the stream since reset()
  explicit operator bool() const { return kind != EventKind::kNone; }
};

struct Step {
  Event event;               // kNone only when the input was consumed entirely and nothing is left to rescan
  std::size_t consumed = 0;  // bytes of the input taken by this call
};

struct ParserCounters {
  std::uint32_t telegrams = 0;
  std::uint32_t acks = 0;
  std::uint32_t naks = 0;
  std::uint32_t crc_errors = 0;  // complete candidates with a bad CRC
  std::uint32_t bad_length = 0;  // candidates with a length field of 0 or above kLmsMaxLengthField
  std::uint32_t truncated = 0;   // candidates still incomplete at end_of_burst()
  std::uint32_t garbage_bytes =
      0;  // bytes dropped outside telegrams (incl. the first byte of each rejected candidate)
};

class StreamParser {
 public:
  explicit StreamParser(Direction direction = Direction::kFromScanner);

  void reset();  // forget buffered bytes and counters
  Step feed(Span<const std::uint8_t> in);
  // The line went quiet: the pending candidate, if any, is truncated. Then call feed() (with an empty
  // span) until it returns no event, to collect what the rescan finds.
  void end_of_burst();

  const ParserCounters& counters() const { return counters_; }
  std::size_t buffered_bytes() const { return end_ - head_; }

 private:
  std::uint8_t expected_address() const;
  // Examines the byte at scan_; returns true with `ev` set when it completes an event.
  bool examine(Event& ev);
  void reject();
  std::uint64_t offset_of(std::size_t index) const { return consumed_total_ - end_ + index; }

  Direction direction_;
  std::uint8_t buf_[kLmsMaxTelegramBytes];
  std::size_t head_ = 0;  // first byte of the candidate
  std::size_t scan_ = 0;  // next byte to examine; [scan_, end_) is the backlog to rescan
  std::size_t end_ = 0;
  bool draining_ = false;
  std::uint64_t consumed_total_ = 0;
  ParserCounters counters_;
};

}  // namespace hybridloc::hal::lms2xx
