// One request line of the command interface: a flat JSON object whose values are strings, numbers,
// true/false or null ({"cmd":"sim_place","x_mm":1200,"y_mm":800,"theta_deg":90}). Parsed in
// place from the line, no heap; nested objects and arrays are refused (no command takes them).
// Called by the localization service for every line it reads.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kRequestMaxBytes = 1024;     // one line, without its newline
inline constexpr std::size_t kRequestMaxFields = 16;      // key/value pairs
inline constexpr std::size_t kRequestKeyCapacity = 32;    // bytes incl. the terminating zero
inline constexpr std::size_t kRequestValueCapacity = 96;  // string values, bytes incl. the zero

enum class JsonValueKind : std::uint8_t { kString, kNumber, kBool, kNull };

struct JsonField {
  char key[kRequestKeyCapacity] = {};
  JsonValueKind kind = JsonValueKind::kNull;
  char text[kRequestValueCapacity] = {};  // kString: the unescaped value
  double number = 0.0;                    // kNumber
  bool boolean = false;                   // kBool
};

class JsonRequest {
 public:
  // Parses one line. kParseError with reason() for anything that is not one flat JSON object
  // (trailing bytes, a duplicate key, a nested value, a bad escape, a non-finite number);
  // kCapacityExceeded for a line, a key, a string or a field count over the limits above.
  Status parse(Span<const char> line);
  const char* reason() const { return reason_; }

  std::size_t size() const { return count_; }
  const JsonField& field(std::size_t i) const { return fields_[i < count_ ? i : 0]; }  // i < size()
  const JsonField* find(const char* key) const;
  // The string value of `key`, or nullptr when absent or not a string.
  const char* string(const char* key) const;
  // kOk with *value, kEmptyInput when absent, kInvalidArgument when not a number.
  Status number(const char* key, double* value) const;

 private:
  Status parse_object(Span<const char> line);

  JsonField fields_[kRequestMaxFields];
  std::size_t count_ = 0;
  const char* reason_ = "";
};

}  // namespace hybridloc::firmware
