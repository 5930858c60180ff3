#include "hybridloc/hal/lms2xx_scan.h"

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal::lms2xx {

namespace {

constexpr std::uint16_t kCountMask = 0x03FF;
constexpr unsigned kInfoShift = 10;
constexpr std::uint16_t kInfoMask = 0x0F;
constexpr unsigned kUnitShift = 14;
constexpr unsigned kFlagsShift = 13;
constexpr std::size_t kCountWordBytes = 2;

std::uint32_t mm_per_unit(RangeUnit unit) {
  return unit == RangeUnit::kCentimetre ? 10u : 1u;
}

}  // namespace

Status decode_scan(const Reply& reply, Scan& out) {
  if (reply.command != kReplyScan || reply.data.size() < kCountWordBytes) return Status::kProtocolError;
  const std::uint16_t word = get_u16_le(&reply.data[0]);
  const std::uint16_t count = word & kCountMask;
  const std::uint16_t unit = static_cast<std::uint16_t>(word >> kUnitShift);
  if (unit > 1 || count == 0) return Status::kProtocolError;
  if (reply.data.size() != kCountWordBytes + 2u * count) return Status::kProtocolError;
  if (count > kLmsMaxScanValues) return Status::kCapacityExceeded;
  out.unit = static_cast<RangeUnit>(unit);
  out.info_bits = static_cast<std::uint8_t>((word >> kInfoShift) & kInfoMask);
  out.count = count;
  out.status = reply.status;
  const std::uint32_t scale = mm_per_unit(out.unit);
  for (std::uint16_t i = 0; i < count; ++i) {
    ScanValue& v = out.values[i];
    v.raw = get_u16_le(&reply.data[kCountWordBytes + 2u * i]);
    v.flags = static_cast<std::uint8_t>(v.raw >> kFlagsShift);
    const std::uint16_t range = v.raw & kRangeMask;
    if (range <= kMaxValidRangeCode) {
      v.code = RangeCode::kValid;
      v.range_mm = range * scale;
    } else {
      v.code = range == kBeyondRangeCode ? RangeCode::kBeyondRange : RangeCode::kNoValue;
      v.range_mm = 0;
    }
  }
  return Status::kOk;
}

std::uint16_t scan_word_from_mm(std::uint32_t range_mm, RangeUnit unit, std::uint8_t flags) {
  const std::uint32_t scale = mm_per_unit(unit);
  std::uint32_t code = range_mm / scale;
  if (scale > 1 && range_mm % scale >= scale / 2) ++code;  // round half up
  if (code > kMaxValidRangeCode) code = kBeyondRangeCode;
  return static_cast<std::uint16_t>(code | (static_cast<std::uint32_t>(flags & 0x7) << kFlagsShift));
}

Result<std::size_t> encode_scan_reply(RangeUnit unit, Span<const std::uint16_t> words, std::uint8_t status,
                                      Span<std::uint8_t> out) {
  if (words.empty() || words.size() > kLmsMaxScanValues) return Status::kInvalidArgument;
  std::uint8_t data[kCountWordBytes + 2 * kLmsMaxScanValues];
  const std::uint16_t word =
      static_cast<std::uint16_t>(words.size() | (static_cast<std::uint16_t>(unit) << kUnitShift));
  put_u16_le(&data[0], word);
  for (std::size_t i = 0; i < words.size(); ++i) put_u16_le(&data[kCountWordBytes + 2 * i], words[i]);
  return encode_reply(kReplyScan, Span<const std::uint8_t>(data, kCountWordBytes + 2 * words.size()), status,
                      out);
}

}  // namespace hybridloc::hal::lms2xx
