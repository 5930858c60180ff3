// JsonRequest: a recursive-descent reader for one flat JSON object (RFC 8259 strings and numbers),
// in place, no heap.
#include "hybridloc/firmware/json_request.h"

#include <cmath>
#include <cstring>

#include "hybridloc/base/utf8.h"

namespace hybridloc::firmware {
namespace {

struct Reader {
  Span<const char> s;
  std::size_t i = 0;
  const char* reason = "";

  bool at_end() const { return i >= s.size(); }
  char peek() const { return at_end() ? '\0' : s[i]; }
  void skip_space() {
    while (!at_end() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n')) ++i;
  }
  Status fail(Status st, const char* why) {
    reason = why;
    return st;
  }
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Appends the UTF-8 encoding of code point cp; false when it does not fit.
bool put_utf8(std::uint32_t cp, char* out, std::size_t capacity, std::size_t* n) {
  char b[4];
  std::size_t len = 0;
  if (cp < 0x80) {
    b[len++] = static_cast<char>(cp);
  } else if (cp < 0x800) {
    b[len++] = static_cast<char>(0xC0 | (cp >> 6));
    b[len++] = static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    b[len++] = static_cast<char>(0xE0 | (cp >> 12));
    b[len++] = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    b[len++] = static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    b[len++] = static_cast<char>(0xF0 | (cp >> 18));
    b[len++] = static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    b[len++] = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    b[len++] = static_cast<char>(0x80 | (cp & 0x3F));
  }
  if (*n + len + 1 > capacity) return false;
  for (std::size_t k = 0; k < len; ++k) out[(*n)++] = b[k];
  return true;
}

Status read_hex4(Reader& r, std::uint32_t* v) {
  if (r.i + 4 > r.s.size()) return r.fail(Status::kParseError, "truncated \\u escape");
  std::uint32_t x = 0;
  for (int k = 0; k < 4; ++k) {
    const int d = hex_digit(r.s[r.i++]);
    if (d < 0) return r.fail(Status::kParseError, "bad \\u escape");
    x = (x << 4) | static_cast<std::uint32_t>(d);
  }
  *v = x;
  return Status::kOk;
}

// A string at r.i (the opening quote), unescaped into out (zero-terminated).
Status read_string(Reader& r, char* out, std::size_t capacity, const char* too_long) {
  if (r.peek() != '"') return r.fail(Status::kParseError, "expected a string");
  ++r.i;
  std::size_t n = 0;
  for (;;) {
    if (r.at_end()) return r.fail(Status::kParseError, "unterminated string");
    const char c = r.s[r.i++];
    if (c == '"') break;
    if (static_cast<unsigned char>(c) < 0x20)
      return r.fail(Status::kParseError, "control character in a string");
    if (static_cast<unsigned char>(c) >= 0x80) {  // a multi-byte character, whole
      const auto* at = reinterpret_cast<const unsigned char*>(r.s.data() + r.i - 1);
      const std::size_t len = utf8_sequence_length(at, r.s.size() - (r.i - 1));
      if (len == 0) return r.fail(Status::kParseError, "a string that is not UTF-8");
      if (n + len + 1 > capacity) return r.fail(Status::kCapacityExceeded, too_long);
      for (std::size_t k = 0; k < len; ++k) out[n++] = static_cast<char>(at[k]);
      r.i += len - 1;
      continue;
    }
    if (c != '\\') {
      if (n + 2 > capacity) return r.fail(Status::kCapacityExceeded, too_long);
      out[n++] = c;
      continue;
    }
    if (r.at_end()) return r.fail(Status::kParseError, "unterminated string");
    const char e = r.s[r.i++];
    char plain = 0;
    switch (e) {
      case '"':
      case '\\':
      case '/':
        plain = e;
        break;
      case 'b':
        plain = '\b';
        break;
      case 'f':
        plain = '\f';
        break;
      case 'n':
        plain = '\n';
        break;
      case 'r':
        plain = '\r';
        break;
      case 't':
        plain = '\t';
        break;
      case 'u': {
        std::uint32_t cp = 0;
        HL_TRY(read_hex4(r, &cp));
        if (cp >= 0xD800 && cp < 0xDC00) {  // a surrogate pair
          std::uint32_t lo = 0;
          if (r.i + 2 > r.s.size() || r.s[r.i] != '\\' || r.s[r.i + 1] != 'u') {
            return r.fail(Status::kParseError, "lone surrogate in \\u escape");
          }
          r.i += 2;
          HL_TRY(read_hex4(r, &lo));
          if (lo < 0xDC00 || lo > 0xDFFF) return r.fail(Status::kParseError, "lone surrogate in \\u escape");
          cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
          return r.fail(Status::kParseError, "lone surrogate in \\u escape");
        }
        if (cp == 0) return r.fail(Status::kParseError, "NUL in a string");
        if (!put_utf8(cp, out, capacity, &n)) return r.fail(Status::kCapacityExceeded, too_long);
        continue;
      }
      default:
        return r.fail(Status::kParseError, "bad escape in a string");
    }
    if (n + 2 > capacity) return r.fail(Status::kCapacityExceeded, too_long);
    out[n++] = plain;
  }
  out[n] = '\0';
  return Status::kOk;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// A JSON number (no leading zeros, no '+', no hex, no NaN), converted exactly enough for a command:
// up to 19 significant digits, then the decimal exponent. Any length (the line's limit bounds it).
Status read_number(Reader& r, double* value) {
  bool negative = false;
  if (r.peek() == '-') {
    negative = true;
    ++r.i;
  }
  if (!is_digit(r.peek())) return r.fail(Status::kParseError, "bad number");
  std::uint64_t mantissa = 0;
  int exp10 = 0;
  int significant = 0;
  auto digit = [&](char c, bool fraction) {
    if (significant < 19) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(c - '0');
      if (mantissa != 0) ++significant;
      if (fraction) --exp10;
    } else if (!fraction) {
      ++exp10;
    }
  };
  if (r.peek() == '0') {
    ++r.i;
    if (is_digit(r.peek())) return r.fail(Status::kParseError, "bad number (leading zero)");
  } else {
    while (is_digit(r.peek())) digit(r.s[r.i++], false);
  }
  if (r.peek() == '.') {
    ++r.i;
    if (!is_digit(r.peek())) return r.fail(Status::kParseError, "bad number");
    while (is_digit(r.peek())) digit(r.s[r.i++], true);
  }
  if (r.peek() == 'e' || r.peek() == 'E') {
    ++r.i;
    bool exp_negative = false;
    if (r.peek() == '+' || r.peek() == '-') exp_negative = r.s[r.i++] == '-';
    if (!is_digit(r.peek())) return r.fail(Status::kParseError, "bad number");
    int e = 0;
    while (is_digit(r.peek())) {
      if (e < 100000) e = e * 10 + (r.s[r.i] - '0');
      ++r.i;
    }
    exp10 += exp_negative ? -e : e;
  }
  // By value: a zero is zero whatever its exponent (0e999); the mantissa's first digit is not zero,
  // so any other value with exp10 > 308 is at least 1e309. Far below the smallest double: zero.
  if (mantissa == 0) {
    *value = negative ? -0.0 : 0.0;
    return Status::kOk;
  }
  if (exp10 > 308) return r.fail(Status::kParseError, "number out of range");
  const double v = exp10 < -400 ? 0.0 : static_cast<double>(mantissa) * std::pow(10.0, exp10);
  if (!std::isfinite(v)) return r.fail(Status::kParseError, "number out of range");
  *value = negative ? -v : v;
  return Status::kOk;
}

bool read_word(Reader& r, const char* word) {
  const std::size_t n = std::strlen(word);
  if (r.i + n > r.s.size() || std::memcmp(r.s.data() + r.i, word, n) != 0) return false;
  r.i += n;
  return true;
}

}  // namespace

Status JsonRequest::parse(Span<const char> line) {
  const Status s = parse_object(line);
  if (s != Status::kOk) count_ = 0;  // nothing of a refused line is kept
  return s;
}

Status JsonRequest::parse_object(Span<const char> line) {
  count_ = 0;
  reason_ = "";
  if (line.size() > kRequestMaxBytes) {
    reason_ = "request line too long";
    return Status::kCapacityExceeded;
  }
  Reader r{line};
  r.skip_space();
  if (r.peek() != '{') return (reason_ = "a request is one JSON object, {...}", Status::kParseError);
  ++r.i;
  r.skip_space();
  if (r.peek() == '}') {
    ++r.i;
  } else {
    for (;;) {
      r.skip_space();
      if (count_ >= kRequestMaxFields) return (reason_ = "too many fields", Status::kCapacityExceeded);
      JsonField& f = fields_[count_];
      f = JsonField();
      Status s = read_string(r, f.key, kRequestKeyCapacity, "key too long");
      if (s != Status::kOk) return (reason_ = r.reason, s);
      for (std::size_t k = 0; k < count_; ++k) {
        if (std::strcmp(fields_[k].key, f.key) == 0) return (reason_ = "duplicate key", Status::kParseError);
      }
      r.skip_space();
      if (r.peek() != ':') return (reason_ = "expected ':' after a key", Status::kParseError);
      ++r.i;
      r.skip_space();
      const char c = r.peek();
      if (c == '"') {
        f.kind = JsonValueKind::kString;
        s = read_string(r, f.text, kRequestValueCapacity, "string value too long");
      } else if (c == '-' || is_digit(c)) {
        f.kind = JsonValueKind::kNumber;
        s = read_number(r, &f.number);
      } else if (read_word(r, "true")) {
        f.kind = JsonValueKind::kBool;
        f.boolean = true;
      } else if (read_word(r, "false")) {
        f.kind = JsonValueKind::kBool;
      } else if (read_word(r, "null")) {
        f.kind = JsonValueKind::kNull;
      } else if (c == '{' || c == '[') {
        return (reason_ = "nested values are not accepted", Status::kParseError);
      } else {
        return (reason_ = "expected a value", Status::kParseError);
      }
      if (s != Status::kOk) return (reason_ = r.reason, s);
      ++count_;
      r.skip_space();
      if (r.peek() == ',') {
        ++r.i;
        continue;
      }
      if (r.peek() == '}') {
        ++r.i;
        break;
      }
      return (reason_ = "expected ',' or '}'", Status::kParseError);
    }
  }
  r.skip_space();
  if (!r.at_end()) return (reason_ = "bytes after the object", Status::kParseError);
  return Status::kOk;
}

const JsonField* JsonRequest::find(const char* key) const {
  for (std::size_t k = 0; k < count_; ++k) {
    if (std::strcmp(fields_[k].key, key) == 0) return &fields_[k];
  }
  return nullptr;
}

const char* JsonRequest::string(const char* key) const {
  const JsonField* f = find(key);
  return f != nullptr && f->kind == JsonValueKind::kString ? f->text : nullptr;
}

Status JsonRequest::number(const char* key, double* value) const {
  const JsonField* f = find(key);
  if (f == nullptr) return Status::kEmptyInput;
  if (f->kind != JsonValueKind::kNumber) return Status::kInvalidArgument;
  *value = f->number;
  return Status::kOk;
}

}  // namespace hybridloc::firmware
