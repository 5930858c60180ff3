// Expedited SDO (CiA 301): every frame is [command][index lo][index hi][subindex][d0..d3], little-endian.
// Client (master) side: download (write) and upload (read) requests, response decoding, aborts.
// Server (simulated drive) side: request decoding and the responses. Values of 1..4 bytes only;
// segmented and block transfers are not supported (kProtocolError).
#pragma once

#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/hal/can_frame.h"

namespace hybridloc::hal::canopen {

struct SdoAddress {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
};
constexpr bool operator==(SdoAddress a, SdoAddress b) {
  return a.index == b.index && a.subindex == b.subindex;
}
constexpr bool operator!=(SdoAddress a, SdoAddress b) {
  return !(a == b);
}

// Command bytes.
inline constexpr std::uint8_t kSdoUploadRequest = 0x40;  // read
inline constexpr std::uint8_t kSdoDownloadAck = 0x60;    // answer to a write
inline constexpr std::uint8_t kSdoAbort = 0x80;
// Abort codes (CiA 301).
inline constexpr std::uint32_t kSdoAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kSdoAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kSdoAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kSdoAbortLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kSdoAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kSdoAbortInvalidValue = 0x06090030;
inline constexpr std::uint32_t kSdoAbortValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kSdoAbortValueTooLow = 0x06090032;
inline constexpr std::uint32_t kSdoAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kSdoAbortDeviceState = 0x08000022;

// A short English text for an abort code; "unknown abort code" for the rest. Never null.
const char* sdo_abort_text(std::uint32_t code);

// ---- Client side (frames on 0x600 + node).
// Write the low `size_bytes` (1..4) bytes of `value`: command 0x2F / 0x2B / 0x27 / 0x23.
Result<CanFrame> sdo_download_request(std::uint8_t node, SdoAddress address, std::uint32_t value,
                                      std::uint8_t size_bytes);
Result<CanFrame> sdo_upload_request(std::uint8_t node, SdoAddress address);

enum class SdoResponseKind : std::uint8_t { kDownloadAck, kUploadData, kAbort };
struct SdoResponse {
  SdoResponseKind kind = SdoResponseKind::kDownloadAck;
  SdoAddress address;
  std::uint32_t value = 0;       // kUploadData: the value, little-endian, zero-extended
  std::uint8_t size_bytes = 0;   // kUploadData: 1..4
  std::uint32_t abort_code = 0;  // kAbort
};
// A frame from the server of `node` (0x580 + node). kProtocolError for another COB-ID, a remote or
// extended frame, an unknown or non-expedited command, or too few bytes. Short frames are accepted
// when they carry what the command needs: 4 bytes for an ack, 4 + n for n data bytes, 8 for an abort.
// An upload answer with the expedited bit and without the size bit carries 4 data bytes (or as many
// as the frame has, when shorter).
Result<SdoResponse> decode_sdo_response(const CanFrame& frame, std::uint8_t node);
// True when the response is about `address` (index and subindex).
constexpr bool sdo_matches(const SdoResponse& r, SdoAddress address) {
  return r.address == address;
}

// Abort frames go both ways: from the server (0x580 + node) or from the client (0x600 + node).
enum class SdoDirection : std::uint8_t { kServerToClient, kClientToServer };
Result<CanFrame> sdo_abort_frame(std::uint8_t node, SdoAddress address, std::uint32_t code,
                                 SdoDirection direction);

// ---- Server side.
enum class SdoRequestKind : std::uint8_t { kDownload, kUpload, kAbort };
struct SdoRequest {
  SdoRequestKind kind = SdoRequestKind::kUpload;
  SdoAddress address;
  std::uint32_t value = 0;       // kDownload
  std::uint8_t size_bytes = 0;   // kDownload: 1..4
  std::uint32_t abort_code = 0;  // kAbort
};
// A frame from the client to `node` (0x600 + node); same length rules as the responses.
Result<SdoRequest> decode_sdo_request(const CanFrame& frame, std::uint8_t node);
Result<CanFrame> sdo_download_ack(std::uint8_t node, SdoAddress address);
// Answer to an upload: command 0x4F / 0x4B / 0x47 / 0x43 for 1 / 2 / 3 / 4 bytes, always 8 bytes long.
Result<CanFrame> sdo_upload_response(std::uint8_t node, SdoAddress address, std::uint32_t value,
                                     std::uint8_t size_bytes);

}  // namespace hybridloc::hal::canopen
