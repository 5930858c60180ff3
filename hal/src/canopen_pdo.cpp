#include "hybridloc/hal/canopen_pdo.h"

#include "hybridloc/hal/byte_order.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal::canopen {

Status validate_pdo_mapping(Span<const std::uint8_t> field_sizes_bytes) {
  if (field_sizes_bytes.empty() || field_sizes_bytes.size() > kPdoMaxFields) return Status::kInvalidArgument;
  std::size_t total = 0;
  for (const std::uint8_t size : field_sizes_bytes) {
    if (size < 1 || size > 4) return Status::kInvalidArgument;
    total += size;
  }
  return total <= kCanMaxDataBytes ? Status::kOk : Status::kInvalidArgument;
}

Result<CanFrame> pdo_frame(std::uint16_t cob_id, Span<const std::uint8_t> field_sizes_bytes,
                           Span<const std::uint32_t> values) {
  HL_TRY(validate_pdo_mapping(field_sizes_bytes));
  if (values.size() != field_sizes_bytes.size() || cob_id > kCanSffMask) return Status::kInvalidArgument;
  CanFrame f;
  f.id = cob_id;
  std::size_t offset = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    put_uint_le(&f.data[offset], values[i], field_sizes_bytes[i]);
    offset += field_sizes_bytes[i];
  }
  f.dlc = static_cast<std::uint8_t>(offset);
  return f;
}

Status parse_pdo(const CanFrame& frame, Span<const std::uint8_t> field_sizes_bytes,
                 Span<std::uint32_t> values_out) {
  HL_TRY(validate_pdo_mapping(field_sizes_bytes));
  if (values_out.size() < field_sizes_bytes.size()) return Status::kBufferTooSmall;
  if (frame.remote || frame.extended || frame.error) return Status::kProtocolError;
  std::size_t total = 0;
  for (const std::uint8_t size : field_sizes_bytes) total += size;
  if (frame.dlc != total) return Status::kProtocolError;
  std::size_t offset = 0;
  for (std::size_t i = 0; i < field_sizes_bytes.size(); ++i) {
    values_out[i] = get_uint_le(&frame.data[offset], field_sizes_bytes[i]);
    offset += field_sizes_bytes[i];
  }
  return Status::kOk;
}

}  // namespace hybridloc::hal::canopen
