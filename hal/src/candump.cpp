#include "hybridloc/hal/candump.h"

namespace hybridloc::hal {

namespace {

constexpr char kHexDigits[] = "0123456789ABCDEF";
constexpr std::size_t kStdIdDigits = 3;
constexpr std::size_t kExtIdDigits = 8;
constexpr std::uint64_t kMicrosPerSecond = 1000000;
constexpr std::uint64_t kMaxSeconds = (UINT64_MAX - (kMicrosPerSecond - 1)) / kMicrosPerSecond;

// Appends characters to a span, remembering overflow instead of writing past its end.
class TextWriter {
 public:
  explicit TextWriter(Span<char> out) : out_(out) {}
  void put(char c) {
    if (len_ + 1 < out_.size()) {
      out_[len_] = c;
    } else {
      overflow_ = true;
    }
    ++len_;
  }
  void put_hex(std::uint32_t v, std::size_t digits) {
    for (std::size_t i = digits; i > 0; --i) put(kHexDigits[(v >> (4 * (i - 1))) & 0xFu]);
  }
  void put_decimal(std::uint64_t v, std::size_t min_digits) {
    char tmp[20];
    std::size_t n = 0;
    do {
      tmp[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < sizeof(tmp));
    while (n < min_digits && n < sizeof(tmp)) tmp[n++] = '0';
    while (n > 0) put(tmp[--n]);
  }
  Result<std::size_t> finish() {
    if (out_.empty() || overflow_) return Status::kBufferTooSmall;
    out_[len_] = '\0';
    return len_;
  }

 private:
  Span<char> out_;
  std::size_t len_ = 0;
  bool overflow_ = false;
};

void write_frame_text(const CanFrame& f, TextWriter& w) {
  if (f.error) {
    w.put_hex(f.id | kCanErrFlag, kExtIdDigits);
  } else if (f.extended) {
    w.put_hex(f.id, kExtIdDigits);
  } else {
    w.put_hex(f.id, kStdIdDigits);
  }
  w.put('#');
  if (f.remote) {
    w.put('R');
    if (f.dlc != 0) w.put(kHexDigits[f.dlc]);
    return;
  }
  for (std::size_t i = 0; i < f.dlc; ++i) w.put_hex(f.data[i], 2);
}

// The text up to the first zero byte, without a trailing "\n" or "\r\n".
Span<const char> trimmed(Span<const char> text) {
  std::size_t n = 0;
  while (n < text.size() && text[n] != '\0') ++n;
  if (n > 0 && text[n - 1] == '\n') --n;
  if (n > 0 && text[n - 1] == '\r') --n;
  return Span<const char>(text.data(), n);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// Interface names: printable ASCII without spaces, as Linux allows for a name that candump prints.
bool is_iface_char(char c) {
  return c > ' ' && c <= '~';
}

Result<CanFrame> parse_frame(Span<const char> t) {
  std::size_t hash = 0;
  while (hash < t.size() && t[hash] != '#') ++hash;
  if (hash == t.size()) return Status::kParseError;
  if (hash != kStdIdDigits && hash != kExtIdDigits) return Status::kParseError;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(t[i]);
    if (v < 0) return Status::kParseError;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  CanFrame f;
  if (hash == kStdIdDigits) {
    if (id > kCanSffMask) return Status::kParseError;
  } else if ((id & kCanErrFlag) != 0) {
    if ((id & (kCanEffFlag | kCanRtrFlag)) != 0) return Status::kParseError;
    f.error = true;
    id &= kCanErrMask;
  } else {
    if (id > kCanEffMask) return Status::kParseError;
    f.extended = true;
  }
  f.id = id;
  std::size_t i = hash + 1;
  if (i < t.size() && (t[i] == 'R' || t[i] == 'r')) {
    if (f.error) return Status::kParseError;
    f.remote = true;
    ++i;
    if (i < t.size()) {
      if (i + 1 != t.size() || !is_digit(t[i]) || t[i] > '8') return Status::kParseError;
      f.dlc = static_cast<std::uint8_t>(t[i] - '0');
    }
    return f;
  }
  bool after_byte = false;
  while (i < t.size()) {
    if (t[i] == '.') {
      if (!after_byte) return Status::kParseError;  // "..", "#." and a leading '#' of CAN FD
      after_byte = false;
      ++i;
      continue;
    }
    if (i + 1 >= t.size()) return Status::kParseError;
    const int hi = hex_value(t[i]);
    const int lo = hex_value(t[i + 1]);
    if (hi < 0 || lo < 0 || f.dlc >= kCanMaxDataBytes) return Status::kParseError;
    f.data[f.dlc++] = static_cast<std::uint8_t>((hi << 4) | lo);
    after_byte = true;
    i += 2;
  }
  if (f.dlc > 0 && !after_byte) return Status::kParseError;  // trailing '.'
  return f;
}

}  // namespace

Result<std::size_t> format_can_frame_text(const CanFrame& frame, Span<char> out) {
  if (validate_can_frame(frame) != Status::kOk) return Status::kInvalidArgument;
  TextWriter w(out);
  write_frame_text(frame, w);
  return w.finish();
}

Result<std::size_t> format_candump_line(const CandumpRecord& record, Span<char> out) {
  if (validate_can_frame(record.frame) != Status::kOk) return Status::kInvalidArgument;
  std::size_t name_len = 0;
  while (name_len < kCanIfaceNameCapacity && record.iface[name_len] != '\0') ++name_len;
  if (name_len == 0 || name_len == kCanIfaceNameCapacity) return Status::kInvalidArgument;
  TextWriter w(out);
  w.put('(');
  w.put_decimal(record.stamp_us / kMicrosPerSecond, 1);
  w.put('.');
  w.put_decimal(record.stamp_us % kMicrosPerSecond, 6);
  w.put(')');
  w.put(' ');
  for (std::size_t i = 0; i < name_len; ++i) {
    const char c = record.iface[i];
    if (!is_iface_char(c)) return Status::kInvalidArgument;
    w.put(c);
  }
  w.put(' ');
  write_frame_text(record.frame, w);
  return w.finish();
}

Result<CanFrame> parse_can_frame_text(Span<const char> text) {
  return parse_frame(trimmed(text));
}

Result<CandumpRecord> parse_candump_line(Span<const char> line) {
  const Span<const char> t = trimmed(line);
  std::size_t i = 0;
  if (t.size() < 1 || t[0] != '(') return Status::kParseError;
  i = 1;
  std::uint64_t seconds = 0;
  const std::size_t seconds_start = i;
  while (i < t.size() && is_digit(t[i])) {
    const std::uint64_t digit = static_cast<std::uint64_t>(t[i] - '0');
    if (seconds > (kMaxSeconds - digit) / 10) return Status::kParseError;  // stamp_us would overflow
    seconds = seconds * 10 + digit;
    ++i;
  }
  if (i == seconds_start || i >= t.size() || t[i] != '.') return Status::kParseError;
  ++i;
  std::uint64_t micros = 0;
  for (int k = 0; k < 6; ++k, ++i) {
    if (i >= t.size() || !is_digit(t[i])) return Status::kParseError;
    micros = micros * 10 + static_cast<std::uint64_t>(t[i] - '0');
  }
  if (i + 1 >= t.size() || t[i] != ')' || t[i + 1] != ' ') return Status::kParseError;
  i += 2;
  CandumpRecord r;
  r.stamp_us = seconds * kMicrosPerSecond + micros;
  std::size_t name_len = 0;
  while (i < t.size() && t[i] != ' ') {
    if (name_len + 1 >= kCanIfaceNameCapacity || !is_iface_char(t[i])) return Status::kParseError;
    r.iface[name_len++] = t[i++];
  }
  if (name_len == 0 || i >= t.size()) return Status::kParseError;
  ++i;  // the space
  const Result<CanFrame> f = parse_frame(t.subspan(i, t.size() - i));
  if (!f.ok()) return f.status();
  r.frame = f.value();
  return r;
}

}  // namespace hybridloc::hal
