#include "hybridloc/hal/can_frame.h"

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal {

namespace {

constexpr std::size_t kRecordIdOffset = 0;
constexpr std::size_t kRecordLenOffset = 4;
constexpr std::size_t kRecordDataOffset = 8;

std::uint32_t id_mask(const CanFrame& f) {
  if (f.error) return kCanErrMask;
  return f.extended ? kCanEffMask : kCanSffMask;
}

}  // namespace

bool operator==(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.dlc != b.dlc || a.extended != b.extended || a.remote != b.remote ||
      a.error != b.error) {
    return false;
  }
  if (a.remote) return true;
  for (std::size_t i = 0; i < a.dlc && i < kCanMaxDataBytes; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

Status validate_can_frame(const CanFrame& frame) {
  if (frame.dlc > kCanMaxDataBytes) return Status::kInvalidArgument;
  if (frame.error && (frame.remote || frame.extended)) return Status::kInvalidArgument;
  if ((frame.id & ~id_mask(frame)) != 0) return Status::kInvalidArgument;
  return Status::kOk;
}

Result<CanFrame> make_can_frame(std::uint32_t id, Span<const std::uint8_t> data, bool extended) {
  if (data.size() > kCanMaxDataBytes) return Status::kInvalidArgument;
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  const Status s = validate_can_frame(f);
  if (s != Status::kOk) return s;
  return f;
}

Result<CanFrame> make_remote_frame(std::uint32_t id, std::uint8_t dlc, bool extended) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = true;
  f.dlc = dlc;
  const Status s = validate_can_frame(f);
  if (s != Status::kOk) return s;
  return f;
}

Status encode_can_record(const CanFrame& frame, Span<std::uint8_t> out) {
  if (out.size() < kCanRecordBytes) return Status::kBufferTooSmall;
  HL_TRY(validate_can_frame(frame));
  std::uint32_t can_id = frame.id;
  if (frame.extended) can_id |= kCanEffFlag;
  if (frame.remote) can_id |= kCanRtrFlag;
  if (frame.error) can_id |= kCanErrFlag;
  for (std::size_t i = 0; i < kCanRecordBytes; ++i) out[i] = 0;
  put_u32_le(&out[kRecordIdOffset], can_id);
  out[kRecordLenOffset] = frame.dlc;
  if (!frame.remote) {
    for (std::size_t i = 0; i < frame.dlc; ++i) out[kRecordDataOffset + i] = frame.data[i];
  }
  return Status::kOk;
}

Result<CanFrame> decode_can_record(Span<const std::uint8_t> record) {
  if (record.size() != kCanRecordBytes) return Status::kProtocolError;
  const std::uint32_t can_id = get_u32_le(&record[kRecordIdOffset]);
  CanFrame f;
  f.extended = (can_id & kCanEffFlag) != 0;
  f.remote = (can_id & kCanRtrFlag) != 0;
  f.error = (can_id & kCanErrFlag) != 0;
  if (f.error) f.extended = false;  // the class bits use 29 bits whatever the EFF flag says
  f.id = can_id & kCanEffMask;
  f.dlc = record[kRecordLenOffset];
  if (validate_can_frame(f) != Status::kOk) return Status::kProtocolError;
  if (!f.remote) {
    for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = record[kRecordDataOffset + i];
  }
  return f;
}

}  // namespace hybridloc::hal
