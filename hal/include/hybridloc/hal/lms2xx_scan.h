// LMS2xx scan data (reply 0xB0) in the 8 m modes: a u16 word (value count in bits 0-9, unit in bits
// 14-15: 00 cm, 01 mm), the values as u16 LE (range in bits 0-12, field/dazzle flags in bits 13-15),
// then the status byte. Range codes: up to 0x1FF6 (8182) a measured range, 0x1FF7 beyond the maximum
// range, 0x1FF8-0x1FFF no valid value (0x1FFA-0x1FFF documented; 0x1FF8/0x1FF9 treated alike).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/lms2xx.h"

namespace hybridloc::hal::lms2xx {

inline constexpr std::uint16_t kRangeMask = 0x1FFF;
inline constexpr std::uint16_t kMaxValidRangeCode = 0x1FF6;
inline constexpr std::uint16_t kBeyondRangeCode = 0x1FF7;
inline constexpr std::uint16_t kNoValueCode = 0x1FFF;  // one of the "no valid value" codes, for encoders

enum class RangeUnit : std::uint8_t { kCentimetre = 0, kMillimetre = 1 };
enum class RangeCode : std::uint8_t { kValid, kBeyondRange, kNoValue };

struct ScanValue {
  std::uint32_t range_mm = 0;  // kValid only, converted from the unit; 0 otherwise
  std::uint16_t raw = 0;       // the word as sent
  std::uint8_t flags = 0;      // bits 13-15 of the word (field A/B, dazzle), shifted down
  RangeCode code = RangeCode::kNoValue;
};

struct Scan {
  RangeUnit unit = RangeUnit::kMillimetre;
  std::uint8_t info_bits = 0;  // bits 10-13 of the count word, kept as sent
  std::uint16_t count = 0;     // values in `values`
  ScanValue values[kLmsMaxScanValues];
  DeviceStatus status;
};

// Decodes a split 0xB0 reply into `out` (a Scan is ~3 KiB: keep it in static storage).
// kProtocolError for another command, a unit code of 2 or 3, a count of 0 or a size that does not
// match the count; kCapacityExceeded for more than kLmsMaxScanValues values.
Status decode_scan(const Reply& reply, Scan& out);

// The word for a range in mm: rounds to the unit; ranges above the 8 m limit become 0x1FF7.
// flags: 0..7 (bits 13-15).
std::uint16_t scan_word_from_mm(std::uint32_t range_mm, RangeUnit unit, std::uint8_t flags = 0);
// Scanner side: a whole 0xB0 telegram from raw words (1..kLmsMaxScanValues of them).
Result<std::size_t> encode_scan_reply(RangeUnit unit, Span<const std::uint16_t> words, std::uint8_t status,
                                      Span<std::uint8_t> out);

}  // namespace hybridloc::hal::lms2xx
