// JsonWriter: JSON text into a fixed buffer, escaped, with a sticky overflow flag.
#include "hybridloc/firmware/json_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/base/utf8.h"

namespace hybridloc::firmware {

void JsonWriter::reset() {
  size_ = 0;
  overflowed_ = buf_.size() == 0;
  depth_ = 0;
  after_key_ = false;
  if (buf_.size() > 0) buf_[0] = '\0';
}

void JsonWriter::put(char c) {
  if (overflowed_ || size_ + 1 >= buf_.size()) {
    overflowed_ = true;
    return;
  }
  buf_[size_++] = c;
  buf_[size_] = '\0';
}

void JsonWriter::put_raw(const char* s) {
  for (; *s != '\0'; ++s) put(*s);
}

void JsonWriter::separator() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (depth_ == 0) return;
  if (!first_[depth_ - 1]) put(',');
  first_[depth_ - 1] = false;
}

void JsonWriter::begin_object() {
  separator();
  put('{');
  if (depth_ < kMaxDepth) {
    first_[depth_++] = true;
  } else {
    overflowed_ = true;
  }
}

void JsonWriter::end_object() {
  if (depth_ > 0) --depth_;
  put('}');
}

void JsonWriter::begin_array(const char* k) {
  if (k != nullptr) key(k);
  separator();
  put('[');
  if (depth_ < kMaxDepth) {
    first_[depth_++] = true;
  } else {
    overflowed_ = true;
  }
}

void JsonWriter::end_array() {
  if (depth_ > 0) --depth_;
  put(']');
}

void JsonWriter::key(const char* k) {
  separator();
  put_escaped(k);
  put(':');
  after_key_ = true;
}

void JsonWriter::string(const char* value) {
  separator();
  put_escaped(value);
}

// Bytes that are not well-formed UTF-8 (a stray byte, an overlong form, a surrogate, a sequence cut
// short) never reach the answer: each such byte is written as U+FFFD, the replacement character.
void JsonWriter::put_escaped(const char* value) {
  put('"');
  const char* p = value != nullptr ? value : "";
  std::size_t left = std::strlen(p);
  while (left > 0) {
    const unsigned char c = static_cast<unsigned char>(*p);
    if (c >= 0x80) {
      const std::size_t len = utf8_sequence_length(reinterpret_cast<const unsigned char*>(p), left);
      if (len == 0) {
        put_raw("\xEF\xBF\xBD");
        ++p;
        --left;
        continue;
      }
      for (std::size_t k = 0; k < len; ++k) put(p[k]);
      p += len;
      left -= len;
      continue;
    }
    if (c == '"' || c == '\\') {
      put('\\');
      put(static_cast<char>(c));
    } else if (c == '\n') {
      put_raw("\\n");
    } else if (c == '\r') {
      put_raw("\\r");
    } else if (c == '\t') {
      put_raw("\\t");
    } else if (c < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      put_raw(esc);
    } else {
      put(static_cast<char>(c));
    }
    ++p;
    --left;
  }
  put('"');
}

void JsonWriter::number(double value, int decimals) {
  separator();
  if (!std::isfinite(value)) {
    put_raw("null");
    return;
  }
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  char text[64];
  const int n = std::snprintf(text, sizeof text, "%.*f", decimals, value);
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof text) {
    put_raw("null");  // |value| beyond 1e50: no command answer has such a figure
    return;
  }
  // "-0.000" reads oddly: a zero is written without its sign.
  bool all_zero = true;
  for (int k = 0; k < n; ++k) {
    if (text[k] >= '1' && text[k] <= '9') all_zero = false;
  }
  put_raw(all_zero && text[0] == '-' ? text + 1 : text);
}

void JsonWriter::integer(std::int64_t value) {
  separator();
  char text[24];
  std::snprintf(text, sizeof text, "%lld", static_cast<long long>(value));
  put_raw(text);
}

void JsonWriter::boolean(bool value) {
  separator();
  put_raw(value ? "true" : "false");
}

void JsonWriter::null() {
  separator();
  put_raw("null");
}

}  // namespace hybridloc::firmware
