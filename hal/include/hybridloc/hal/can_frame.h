// CanFrame: one classic CAN 2.0 frame (11-bit or 29-bit identifier, up to 8 data bytes), and its
// conversion to and from the 16-byte Linux `struct can_frame` record that SocketCAN (and our
// AF_UNIX socketpair stand-in) reads and writes. The record layout is written out here, without
// Linux headers: can_id (u32, little-endian on our targets, flag bits 0x80000000 extended,
// 0x40000000 remote, 0x20000000 error) at offset 0, length at offset 4, three zero bytes, data at 8.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal {

inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;  // extended (29-bit) identifier
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  // remote transmission request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  // error frame (id holds the class bits)
inline constexpr std::uint32_t kCanSffMask = 0x000007FFu;
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;
inline constexpr std::uint32_t kCanErrMask = 0x1FFFFFFFu;

struct CanFrame {
  // 11-bit identifier (standard), 29-bit identifier (extended), or the error class bits (error frame).
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;  // 0..8; for a remote frame the requested length (no data travels)
  bool extended = false;
  bool remote = false;
  bool error = false;
  std::uint8_t data[kCanMaxDataBytes] = {};  // bytes past dlc are zero in frames our codecs make
};

// Equal identifier, flags, dlc and the first dlc data bytes (none for a remote frame).
bool operator==(const CanFrame& a, const CanFrame& b);
inline bool operator!=(const CanFrame& a, const CanFrame& b) {
  return !(a == b);
}

// A data frame with a standard (extended = false) or extended identifier. kInvalidArgument when the
// identifier does not fit its width or there are more than 8 bytes.
Result<CanFrame> make_can_frame(std::uint32_t id, Span<const std::uint8_t> data, bool extended = false);
// A remote frame asking for `dlc` bytes.
Result<CanFrame> make_remote_frame(std::uint32_t id, std::uint8_t dlc, bool extended = false);

// kOk when the frame can go on a wire: identifier within its mask, dlc <= 8, and an error frame
// neither remote nor extended (its class bits always use the 29-bit mask).
Status validate_can_frame(const CanFrame& frame);

// The 16-byte record. `out` must hold kCanRecordBytes; the frame must validate.
Status encode_can_record(const CanFrame& frame, Span<std::uint8_t> out);
// Exactly kCanRecordBytes. kProtocolError when the length byte exceeds 8, when an identifier has bits
// outside its mask, or when both the remote and the error flag are set. The extended flag of an error
// frame is ignored. Padding bytes are ignored; data
// bytes past the length are dropped (zero in the result), and so is the data of a remote frame.
Result<CanFrame> decode_can_record(Span<const std::uint8_t> record);

}  // namespace hybridloc::hal
