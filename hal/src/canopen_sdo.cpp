#include "hybridloc/hal/canopen_sdo.h"

#include "hybridloc/hal/byte_order.h"
#include "hybridloc/hal/canopen.h"

namespace hybridloc::hal::canopen {

namespace {

// Command byte layout of the initiate commands: ccs/scs in bits 5-7, n (4 - size) in bits 2-3,
// e (expedited) bit 1, s (size indicated) bit 0.
constexpr std::uint8_t kSpecifierMask = 0xE0;
constexpr std::uint8_t kInitiateDownload = 0x20;  // client: ccs 1
constexpr std::uint8_t kInitiateUpload = 0x40;    // client ccs 2, server scs 2
constexpr std::uint8_t kExpeditedBit = 0x02;
constexpr std::uint8_t kSizeBit = 0x01;
constexpr std::size_t kHeaderBytes = 4;  // command, index (2), subindex
constexpr std::size_t kFrameBytes = 8;

CanFrame sdo_frame(std::uint16_t cob_id, std::uint8_t command, SdoAddress address) {
  CanFrame f;
  f.id = cob_id;
  f.dlc = kFrameBytes;
  f.data[0] = command;
  put_u16_le(&f.data[1], address.index);
  f.data[3] = address.subindex;
  return f;
}

std::uint8_t expedited_command(std::uint8_t specifier, std::uint8_t size_bytes) {
  return static_cast<std::uint8_t>(specifier | ((4 - size_bytes) << 2) | kExpeditedBit | kSizeBit);
}

bool is_sdo_frame(const CanFrame& f, std::uint16_t cob_id) {
  return !f.extended && !f.remote && !f.error && f.id == cob_id && f.dlc >= kHeaderBytes;
}

// Size of the expedited data of an initiate command, or 0 when the frame cannot carry it.
std::uint8_t expedited_size(const CanFrame& f) {
  const std::uint8_t cmd = f.data[0];
  if ((cmd & kExpeditedBit) == 0) return 0;  // segmented transfer: not supported
  const std::size_t available = f.dlc - kHeaderBytes;
  std::size_t size = 4;
  if ((cmd & kSizeBit) != 0) {
    size = 4 - ((cmd >> 2) & 3);
    if (available < size) return 0;
  } else if (available < size) {
    size = available;  // e without s on a short frame: the bytes it has
  }
  return static_cast<std::uint8_t>(size);
}

}  // namespace

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case kSdoAbortTimeout:
      return "SDO protocol timed out";
    case kSdoAbortReadOnly:
      return "attempt to write a read-only object";
    case kSdoAbortNoObject:
      return "object does not exist in the object dictionary";
    case kSdoAbortLengthMismatch:
      return "data type does not match, length of service parameter does not match";
    case kSdoAbortNoSubindex:
      return "subindex does not exist";
    case kSdoAbortInvalidValue:
      return "invalid value for parameter";
    case kSdoAbortValueTooHigh:
      return "value of parameter written too high";
    case kSdoAbortValueTooLow:
      return "value of parameter written too low";
    case kSdoAbortGeneral:
      return "general error";
    case kSdoAbortDeviceState:
      return "data cannot be transferred or stored because of the present device state";
    default:
      break;
  }
  return "unknown abort code";
}

Result<CanFrame> sdo_download_request(std::uint8_t node, SdoAddress address, std::uint32_t value,
                                      std::uint8_t size_bytes) {
  if (!valid_node_id(node) || size_bytes < 1 || size_bytes > 4) return Status::kInvalidArgument;
  CanFrame f = sdo_frame(sdo_rx_cob_id(node), expedited_command(kInitiateDownload, size_bytes), address);
  put_uint_le(&f.data[kHeaderBytes], value, size_bytes);
  return f;
}

Result<CanFrame> sdo_upload_request(std::uint8_t node, SdoAddress address) {
  if (!valid_node_id(node)) return Status::kInvalidArgument;
  return sdo_frame(sdo_rx_cob_id(node), kSdoUploadRequest, address);
}

Result<SdoResponse> decode_sdo_response(const CanFrame& frame, std::uint8_t node) {
  if (!valid_node_id(node) || !is_sdo_frame(frame, sdo_tx_cob_id(node))) return Status::kProtocolError;
  SdoResponse r;
  r.address.index = get_u16_le(&frame.data[1]);
  r.address.subindex = frame.data[3];
  const std::uint8_t cmd = frame.data[0];
  if (cmd == kSdoDownloadAck) {
    r.kind = SdoResponseKind::kDownloadAck;
    return r;
  }
  if (cmd == kSdoAbort) {
    if (frame.dlc < kFrameBytes) return Status::kProtocolError;
    r.kind = SdoResponseKind::kAbort;
    r.abort_code = get_u32_le(&frame.data[kHeaderBytes]);
    return r;
  }
  if ((cmd & kSpecifierMask) != kInitiateUpload || (cmd & 0x10) != 0) return Status::kProtocolError;
  const std::uint8_t size = expedited_size(frame);
  if (size == 0) return Status::kProtocolError;
  r.kind = SdoResponseKind::kUploadData;
  r.size_bytes = size;
  r.value = get_uint_le(&frame.data[kHeaderBytes], size);
  return r;
}

Result<CanFrame> sdo_abort_frame(std::uint8_t node, SdoAddress address, std::uint32_t code,
                                 SdoDirection direction) {
  if (!valid_node_id(node)) return Status::kInvalidArgument;
  const std::uint16_t cob =
      direction == SdoDirection::kServerToClient ? sdo_tx_cob_id(node) : sdo_rx_cob_id(node);
  CanFrame f = sdo_frame(cob, kSdoAbort, address);
  put_u32_le(&f.data[kHeaderBytes], code);
  return f;
}

Result<SdoRequest> decode_sdo_request(const CanFrame& frame, std::uint8_t node) {
  if (!valid_node_id(node) || !is_sdo_frame(frame, sdo_rx_cob_id(node))) return Status::kProtocolError;
  SdoRequest r;
  r.address.index = get_u16_le(&frame.data[1]);
  r.address.subindex = frame.data[3];
  const std::uint8_t cmd = frame.data[0];
  if (cmd == kSdoUploadRequest) {
    r.kind = SdoRequestKind::kUpload;
    return r;
  }
  if (cmd == kSdoAbort) {
    if (frame.dlc < kFrameBytes) return Status::kProtocolError;
    r.kind = SdoRequestKind::kAbort;
    r.abort_code = get_u32_le(&frame.data[kHeaderBytes]);
    return r;
  }
  if ((cmd & kSpecifierMask) != kInitiateDownload || (cmd & 0x10) != 0) return Status::kProtocolError;
  const std::uint8_t size = expedited_size(frame);
  if (size == 0) return Status::kProtocolError;
  r.kind = SdoRequestKind::kDownload;
  r.size_bytes = size;
  r.value = get_uint_le(&frame.data[kHeaderBytes], size);
  return r;
}

Result<CanFrame> sdo_download_ack(std::uint8_t node, SdoAddress address) {
  if (!valid_node_id(node)) return Status::kInvalidArgument;
  return sdo_frame(sdo_tx_cob_id(node), kSdoDownloadAck, address);
}

Result<CanFrame> sdo_upload_response(std::uint8_t node, SdoAddress address, std::uint32_t value,
                                     std::uint8_t size_bytes) {
  if (!valid_node_id(node) || size_bytes < 1 || size_bytes > 4) return Status::kInvalidArgument;
  CanFrame f = sdo_frame(sdo_tx_cob_id(node), expedited_command(kInitiateUpload, size_bytes), address);
  put_uint_le(&f.data[kHeaderBytes], value, size_bytes);
  return f;
}

}  // namespace hybridloc::hal::canopen
