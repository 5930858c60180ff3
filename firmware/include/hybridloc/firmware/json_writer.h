// Writes one answer line of the command interface as JSON into a fixed buffer, no heap. Keys and
// string values are escaped; numbers are finite (NaN or infinity is written as null). A write that
// does not fit sets overflowed() and the line stays a valid prefix that the caller replaces by an
// error answer. Called by the localization service.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"

namespace hybridloc::firmware {

class JsonWriter {
 public:
  explicit JsonWriter(Span<char> buffer) : buf_(buffer) { reset(); }

  void reset();
  void begin_object();
  void end_object();
  void begin_array(const char* key);  // key = nullptr inside an array
  void end_array();
  void key(const char* key);  // then exactly one value call
  void string(const char* value);
  void number(double value, int decimals);
  void integer(std::int64_t value);
  void boolean(bool value);
  void null();
  // Key and value in one call (inside an object).
  void field(const char* k, const char* value) {
    key(k);
    string(value);
  }
  void field(const char* k, double value, int decimals) {
    key(k);
    number(value, decimals);
  }
  void field_int(const char* k, std::int64_t value) {
    key(k);
    integer(value);
  }
  void field_bool(const char* k, bool value) {
    key(k);
    boolean(value);
  }

  const char* c_str() const { return buf_.data(); }
  std::size_t size() const { return size_; }
  bool overflowed() const { return overflowed_; }

 private:
  void put(char c);
  void put_raw(const char* s);
  void put_escaped(const char* s);  // "s" with JSON escapes
  void separator();                 // a comma before every element but the first of its container

  static constexpr std::size_t kMaxDepth = 8;
  Span<char> buf_;
  std::size_t size_ = 0;
  bool overflowed_ = false;
  std::size_t depth_ = 0;
  bool first_[kMaxDepth] = {};
  bool after_key_ = false;
};

}  // namespace hybridloc::firmware
