// SICK LMS2xx (LMS200 / LMS291) telegrams: 0x02 | address | length (u16 LE: command + data [+ status])
// | command | data... | CRC (u16 LE over everything from 0x02 to the last byte before it).
// The host sends to address 0x00; the scanner answers from 0x80 with command = request | 0x80 and a
// status byte as the last byte before the CRC. Every request is first answered by one ACK (0x06) or
// NAK (0x15) byte. Encoders and decoders for both sides: the host driver and the simulated scanner.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal::lms2xx {

inline constexpr std::uint8_t kStx = 0x02;
inline constexpr std::uint8_t kAckByte = 0x06;
inline constexpr std::uint8_t kNakByte = 0x15;
inline constexpr std::uint8_t kAddressToScanner = 0x00;
inline constexpr std::uint8_t kAddressFromScanner = 0x80;
inline constexpr std::uint8_t kReplyBit = 0x80;  // reply command = request command | 0x80

// Request commands.
inline constexpr std::uint8_t kCmdReset = 0x10;
inline constexpr std::uint8_t kCmdChangeMode = 0x20;
inline constexpr std::uint8_t kCmdRequestScan = 0x30;  // data 0x01: all values
inline constexpr std::uint8_t kCmdRequestStatus = 0x31;
inline constexpr std::uint8_t kCmdSetVariant = 0x3B;
inline constexpr std::uint8_t kScanAllValues = 0x01;
// Reply commands.
inline constexpr std::uint8_t kReplyChangeMode = 0xA0;
inline constexpr std::uint8_t kReplyScan = 0xB0;
inline constexpr std::uint8_t kReplyStatus = 0xB1;
inline constexpr std::uint8_t kReplyVariant = 0xBB;

// Operating modes (data of command 0x20). The unit powers up at 9600 baud.
enum class Mode : std::uint8_t {
  kStreamAllValues = 0x24,
  kValuesOnRequest = 0x25,
  kBaud38400 = 0x40,
  kBaud19200 = 0x41,
  kBaud9600 = 0x42,
  kBaud500000 = 0x48,
};
bool is_known_mode(std::uint8_t code);
// Baud rate selected by a mode, or 0 for the non-baud modes.
std::uint32_t mode_baud(Mode mode);

// The SICK CRC: register 0, previous byte 0; per byte b: shift left one within 16 bits, XOR 0x8005 if
// the top bit was set; then XOR (previous << 8 | b); previous = b.
std::uint16_t crc16(Span<const std::uint8_t> bytes);

// A checked telegram; `data` is every byte after the command and before the CRC (for replies its
// last byte is the status byte) and points into the buffer that was decoded.
struct Telegram {
  std::uint8_t address = 0;
  std::uint8_t command = 0;
  Span<const std::uint8_t> data;
};

// Writes a whole telegram with length = 1 + data.size(); returns its size in bytes.
// kInvalidArgument when the length would exceed kLmsMaxLengthField, kBufferTooSmall for a short `out`.
Result<std::size_t> encode_telegram(std::uint8_t address, std::uint8_t command, Span<const std::uint8_t> data,
                                    Span<std::uint8_t> out);
// Exactly one telegram: kProtocolError for a wrong start byte, a length of 0 or above
// kLmsMaxLengthField, or a size that does not match the length; kCrcError for a bad CRC.
Result<Telegram> decode_telegram(Span<const std::uint8_t> bytes);

// ---- Requests (host -> scanner).
enum class RequestKind : std::uint8_t { kReset, kChangeMode, kRequestScan, kRequestStatus, kSetVariant };
struct Request {
  RequestKind kind = RequestKind::kRequestStatus;
  Mode mode = Mode::kValuesOnRequest;  // kChangeMode
  std::uint16_t angle_deg = 180;       // kSetVariant: 100 or 180
  std::uint16_t resolution_cdeg = 50;  // kSetVariant: 1/100 degree: 25, 50 or 100
};
// True for the variants the LMS2xx offers: 180° at 0.5° or 1°, 100° at 0.25°, 0.5° or 1°.
bool variant_supported(std::uint16_t angle_deg, std::uint16_t resolution_cdeg);
// Values per scan of a variant: angle / resolution + 1 (361 for 180° at 0.5°), 0 when unsupported.
std::uint16_t variant_value_count(std::uint16_t angle_deg, std::uint16_t resolution_cdeg);
// kInvalidArgument for an unknown mode or an unsupported variant.
Result<std::size_t> encode_request(const Request& request, Span<std::uint8_t> out);
// Scanner side: kProtocolError for another address, an unknown command, or data that does not fit
// the command. A variant request is decoded as sent, supported or not (the scanner answers it).
Result<Request> decode_request(const Telegram& telegram);

// ---- Replies (scanner -> host).
enum class Severity : std::uint8_t {
  kNone = 0,
  kInfo = 1,
  kWarning = 2,
  kError = 3,
  kFatal = 4,
  kUnknown = 7
};
struct DeviceStatus {
  std::uint8_t raw = 0;
  Severity severity = Severity::kNone;  // low 3 bits (5..7 are kUnknown)
  bool implausible = false;             // bit 6: implausible measured values
  bool pollution = false;               // bit 7: front screen pollution
};
DeviceStatus decode_status_byte(std::uint8_t status);

struct Reply {
  std::uint8_t command = 0;
  Span<const std::uint8_t> data;  // without the status byte
  DeviceStatus status;
};
// kProtocolError unless from address 0x80, a reply command (bit 7) and at least the status byte.
Result<Reply> split_reply(const Telegram& telegram);
// Writes a reply telegram from 0x80: command, data, status byte, CRC.
Result<std::size_t> encode_reply(std::uint8_t command, Span<const std::uint8_t> data, std::uint8_t status,
                                 Span<std::uint8_t> out);

// Mode change reply 0xA0: one byte, 0x00 = accepted (other values: refused, with the scanner's reason).
struct ModeChangeReply {
  bool accepted = false;
  std::uint8_t code = 0;
};
Result<ModeChangeReply> decode_mode_change_reply(const Reply& reply);

// Variant reply 0xBB: 0x01 switched / 0x00 refused, then the angle (u16, degrees) and resolution
// (u16, 1/100 degree) now in use.
struct VariantReply {
  bool accepted = false;
  std::uint16_t angle_deg = 0;
  std::uint16_t resolution_cdeg = 0;
};
Result<VariantReply> decode_variant_reply(const Reply& reply);
Result<std::size_t> encode_variant_reply(const VariantReply& reply, std::uint8_t status,
                                         Span<std::uint8_t> out);

}  // namespace hybridloc::hal::lms2xx
