// PDO frames for a given mapping: the fields, in order, each 1..4 bytes, little-endian, packed
// from data[0]; the frame is exactly as long as the mapping (CiA 301 treats other lengths as an error).
// Values travel as u32; signed objects (I8/I16/I32) come back with sign_extend() from byte_order.h.
#pragma once

#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/can_frame.h"

namespace hybridloc::hal::canopen {

// kOk when there are 1..kPdoMaxFields fields of 1..4 bytes and 8 bytes at most in all.
Status validate_pdo_mapping(Span<const std::uint8_t> field_sizes_bytes);
// One value per field (only the low size bytes of each are sent). kInvalidArgument for a bad
// mapping, a value count that differs from the field count, or a COB-ID above 0x7FF.
Result<CanFrame> pdo_frame(std::uint16_t cob_id, Span<const std::uint8_t> field_sizes_bytes,
                           Span<const std::uint32_t> values);
// Fills values_out[0..fields). kInvalidArgument for a bad mapping, kBufferTooSmall when values_out is
// shorter than the mapping, kProtocolError for a remote/extended/error frame or a length that is not
// the mapping's. The COB-ID is the caller's to check.
Status parse_pdo(const CanFrame& frame, Span<const std::uint8_t> field_sizes_bytes,
                 Span<std::uint32_t> values_out);

}  // namespace hybridloc::hal::canopen
