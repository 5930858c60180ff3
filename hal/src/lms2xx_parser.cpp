#include "hybridloc/hal/lms2xx_parser.h"

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal::lms2xx {

namespace {

constexpr std::size_t kCommandIndex = kLmsHeaderBytes;
constexpr std::size_t kLengthLastIndex = 3;  // the length field is complete with this byte

}  // namespace

StreamParser::StreamParser(Direction direction) : direction_(direction) {}

void StreamParser::reset() {
  head_ = scan_ = end_ = 0;
  draining_ = false;
  consumed_total_ = 0;
  counters_ = ParserCounters();
}

std::uint8_t StreamParser::expected_address() const {
  return direction_ == Direction::kFromScanner ? kAddressFromScanner : kAddressToScanner;
}

void StreamParser::reject() {
  ++counters_.garbage_bytes;  // the false start byte; the rest is rescanned
  ++head_;
  scan_ = head_;
}

bool StreamParser::examine(Event& ev) {
  const std::size_t k = scan_ - head_;  // index of this byte in the candidate
  const std::uint8_t b = buf_[scan_];
  if (k == 0) {
    if (b == kStx) {
      ++scan_;
      return false;
    }
    const std::uint64_t at = offset_of(scan_);
    ++head_;
    ++scan_;
    if (direction_ == Direction::kFromScanner && (b == kAckByte || b == kNakByte)) {
      ev.kind = b == kAckByte ? EventKind::kAck : EventKind::kNak;
      ev.stream_offset = at;
      ++(b == kAckByte ? counters_.acks : counters_.naks);
      return true;
    }
    ++counters_.garbage_bytes;
    return false;
  }
  if (k == 1) {
    if (b != expected_address()) {
      reject();
      return false;
    }
    ++scan_;
    return false;
  }
  if (k < kLengthLastIndex) {
    ++scan_;
    return false;
  }
  const std::size_t length = get_u16_le(&buf_[head_ + 2]);
  if (k == kLengthLastIndex) {
    if (length == 0 || length > kLmsMaxLengthField) {
      ++counters_.bad_length;
      reject();
      return false;
    }
    ++scan_;
    return false;
  }
  const std::size_t total = kLmsHeaderBytes + length + kLmsCrcBytes;
  if (k + 1 < total) {
    ++scan_;
    return false;
  }
  const std::size_t crc_at = head_ + total - kLmsCrcBytes;
  const std::uint16_t crc = crc16(Span<const std::uint8_t>(&buf_[head_], total - kLmsCrcBytes));
  if (crc != get_u16_le(&buf_[crc_at])) {
    ++counters_.crc_errors;
    reject();
    return false;
  }
  ev.kind = EventKind::kTelegram;
  ev.stream_offset = offset_of(head_);
  ev.telegram.address = buf_[head_ + 1];
  ev.telegram.command = buf_[head_ + kCommandIndex];
  ev.telegram.data = Span<const std::uint8_t>(&buf_[head_ + kCommandIndex + 1], length - 1);
  ++counters_.telegrams;
  head_ = scan_ = scan_ + 1;
  return true;
}

Step StreamParser::feed(Span<const std::uint8_t> in) {
  Step step;
  for (;;) {
    if (head_ == end_) head_ = scan_ = end_ = 0;  // nothing buffered
    if (scan_ < end_) {
      if (examine(step.event)) return step;
      continue;
    }
    if (draining_) {
      if (head_ < end_) {
        ++counters_.truncated;
        reject();
        continue;
      }
      draining_ = false;
    }
    if (step.consumed >= in.size()) return step;
    const std::uint8_t b = in[step.consumed++];
    ++consumed_total_;
    if (end_ == sizeof(buf_)) {  // make room: move the candidate to the front
      const std::size_t n = end_ - head_;
      for (std::size_t i = 0; i < n; ++i) buf_[i] = buf_[head_ + i];
      scan_ -= head_;
      end_ = n;
      head_ = 0;
    }
    buf_[end_++] = b;
  }
}

void StreamParser::end_of_burst() {
  draining_ = true;
}

}  // namespace hybridloc::hal::lms2xx
