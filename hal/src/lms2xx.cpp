#include "hybridloc/hal/lms2xx.h"

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal::lms2xx {

namespace {

constexpr std::uint16_t kCrcPolynomial = 0x8005;
constexpr std::size_t kFramingBytes = kLmsHeaderBytes + kLmsCrcBytes;
constexpr std::uint8_t kVariantSwitched = 0x01;
constexpr std::size_t kVariantReplyBytes = 5;  // accepted, angle (2), resolution (2)

}  // namespace

bool is_known_mode(std::uint8_t code) {
  switch (static_cast<Mode>(code)) {
    case Mode::kStreamAllValues:
    case Mode::kValuesOnRequest:
    case Mode::kBaud38400:
    case Mode::kBaud19200:
    case Mode::kBaud9600:
    case Mode::kBaud500000:
      return true;
  }
  return false;
}

std::uint32_t mode_baud(Mode mode) {
  switch (mode) {
    case Mode::kBaud38400:
      return 38400;
    case Mode::kBaud19200:
      return 19200;
    case Mode::kBaud9600:
      return 9600;
    case Mode::kBaud500000:
      return 500000;
    case Mode::kStreamAllValues:
    case Mode::kValuesOnRequest:
      break;
  }
  return 0;
}

std::uint16_t crc16(Span<const std::uint8_t> bytes) {
  std::uint16_t reg = 0;
  std::uint8_t previous = 0;
  for (const std::uint8_t b : bytes) {
    if ((reg & 0x8000) != 0) {
      reg = static_cast<std::uint16_t>((reg << 1) ^ kCrcPolynomial);
    } else {
      reg = static_cast<std::uint16_t>(reg << 1);
    }
    reg = static_cast<std::uint16_t>(reg ^ ((previous << 8) | b));
    previous = b;
  }
  return reg;
}

Result<std::size_t> encode_telegram(std::uint8_t address, std::uint8_t command, Span<const std::uint8_t> data,
                                    Span<std::uint8_t> out) {
  const std::size_t length = 1 + data.size();
  if (length > kLmsMaxLengthField) return Status::kInvalidArgument;
  const std::size_t total = length + kFramingBytes;
  if (out.size() < total) return Status::kBufferTooSmall;
  out[0] = kStx;
  out[1] = address;
  put_u16_le(&out[2], static_cast<std::uint16_t>(length));
  out[4] = command;
  for (std::size_t i = 0; i < data.size(); ++i) out[5 + i] = data[i];
  const std::uint16_t crc = crc16(Span<const std::uint8_t>(out.data(), total - kLmsCrcBytes));
  put_u16_le(&out[total - kLmsCrcBytes], crc);
  return total;
}

Result<Telegram> decode_telegram(Span<const std::uint8_t> bytes) {
  if (bytes.size() < kFramingBytes + 1 || bytes[0] != kStx) return Status::kProtocolError;
  const std::size_t length = get_u16_le(&bytes[2]);
  if (length == 0 || length > kLmsMaxLengthField || bytes.size() != length + kFramingBytes) {
    return Status::kProtocolError;
  }
  const std::size_t crc_at = bytes.size() - kLmsCrcBytes;
  if (crc16(Span<const std::uint8_t>(bytes.data(), crc_at)) != get_u16_le(&bytes[crc_at]))
    return Status::kCrcError;
  Telegram t;
  t.address = bytes[1];
  t.command = bytes[4];
  t.data = Span<const std::uint8_t>(bytes.data() + 5, length - 1);
  return t;
}

bool variant_supported(std::uint16_t angle_deg, std::uint16_t resolution_cdeg) {
  if (angle_deg == 180) return resolution_cdeg == 50 || resolution_cdeg == 100;
  if (angle_deg == 100) return resolution_cdeg == 25 || resolution_cdeg == 50 || resolution_cdeg == 100;
  return false;
}

std::uint16_t variant_value_count(std::uint16_t angle_deg, std::uint16_t resolution_cdeg) {
  if (!variant_supported(angle_deg, resolution_cdeg)) return 0;
  return static_cast<std::uint16_t>(angle_deg * 100u / resolution_cdeg + 1u);
}

Result<std::size_t> encode_request(const Request& request, Span<std::uint8_t> out) {
  std::uint8_t data[4] = {};
  std::size_t n = 0;
  std::uint8_t command = 0;
  switch (request.kind) {
    case RequestKind::kReset:
      command = kCmdReset;
      break;
    case RequestKind::kRequestStatus:
      command = kCmdRequestStatus;
      break;
    case RequestKind::kRequestScan:
      command = kCmdRequestScan;
      data[n++] = kScanAllValues;
      break;
    case RequestKind::kChangeMode:
      if (!is_known_mode(static_cast<std::uint8_t>(request.mode))) return Status::kInvalidArgument;
      command = kCmdChangeMode;
      data[n++] = static_cast<std::uint8_t>(request.mode);
      break;
    case RequestKind::kSetVariant:
      if (!variant_supported(request.angle_deg, request.resolution_cdeg)) return Status::kInvalidArgument;
      command = kCmdSetVariant;
      put_u16_le(&data[0], request.angle_deg);
      put_u16_le(&data[2], request.resolution_cdeg);
      n = 4;
      break;
    default:
      return Status::kInvalidArgument;
  }
  return encode_telegram(kAddressToScanner, command, Span<const std::uint8_t>(data, n), out);
}

Result<Request> decode_request(const Telegram& telegram) {
  if (telegram.address != kAddressToScanner) return Status::kProtocolError;
  Request r;
  const Span<const std::uint8_t> d = telegram.data;
  switch (telegram.command) {
    case kCmdReset:
      if (!d.empty()) return Status::kProtocolError;
      r.kind = RequestKind::kReset;
      return r;
    case kCmdRequestStatus:
      if (!d.empty()) return Status::kProtocolError;
      r.kind = RequestKind::kRequestStatus;
      return r;
    case kCmdRequestScan:
      if (d.size() != 1 || d[0] != kScanAllValues) return Status::kProtocolError;
      r.kind = RequestKind::kRequestScan;
      return r;
    case kCmdChangeMode:
      if (d.size() != 1 || !is_known_mode(d[0])) return Status::kProtocolError;
      r.kind = RequestKind::kChangeMode;
      r.mode = static_cast<Mode>(d[0]);
      return r;
    case kCmdSetVariant:
      if (d.size() != 4) return Status::kProtocolError;
      r.kind = RequestKind::kSetVariant;
      r.angle_deg = get_u16_le(&d[0]);
      r.resolution_cdeg = get_u16_le(&d[2]);
      return r;
    default:
      break;
  }
  return Status::kProtocolError;
}

DeviceStatus decode_status_byte(std::uint8_t status) {
  DeviceStatus s;
  s.raw = status;
  const std::uint8_t level = status & 0x07;
  s.severity = level <= 4 ? static_cast<Severity>(level) : Severity::kUnknown;
  s.implausible = (status & 0x40) != 0;
  s.pollution = (status & 0x80) != 0;
  return s;
}

Result<Reply> split_reply(const Telegram& telegram) {
  if (telegram.address != kAddressFromScanner || (telegram.command & kReplyBit) == 0 ||
      telegram.data.empty()) {
    return Status::kProtocolError;
  }
  Reply r;
  r.command = telegram.command;
  r.data = Span<const std::uint8_t>(telegram.data.data(), telegram.data.size() - 1);
  r.status = decode_status_byte(telegram.data[telegram.data.size() - 1]);
  return r;
}

Result<std::size_t> encode_reply(std::uint8_t command, Span<const std::uint8_t> data, std::uint8_t status,
                                 Span<std::uint8_t> out) {
  if ((command & kReplyBit) == 0) return Status::kInvalidArgument;
  const std::size_t length = 1 + data.size() + 1;
  if (length > kLmsMaxLengthField) return Status::kInvalidArgument;
  const std::size_t total = length + kFramingBytes;
  if (out.size() < total) return Status::kBufferTooSmall;
  out[0] = kStx;
  out[1] = kAddressFromScanner;
  put_u16_le(&out[2], static_cast<std::uint16_t>(length));
  out[4] = command;
  for (std::size_t i = 0; i < data.size(); ++i) out[5 + i] = data[i];
  out[5 + data.size()] = status;
  const std::uint16_t crc = crc16(Span<const std::uint8_t>(out.data(), total - kLmsCrcBytes));
  put_u16_le(&out[total - kLmsCrcBytes], crc);
  return total;
}

Result<ModeChangeReply> decode_mode_change_reply(const Reply& reply) {
  if (reply.command != kReplyChangeMode || reply.data.size() != 1) return Status::kProtocolError;
  ModeChangeReply m;
  m.code = reply.data[0];
  m.accepted = m.code == 0;
  return m;
}

Result<VariantReply> decode_variant_reply(const Reply& reply) {
  if (reply.command != kReplyVariant || reply.data.size() != kVariantReplyBytes)
    return Status::kProtocolError;
  if (reply.data[0] != kVariantSwitched && reply.data[0] != 0x00) return Status::kProtocolError;
  VariantReply v;
  v.accepted = reply.data[0] == kVariantSwitched;
  v.angle_deg = get_u16_le(&reply.data[1]);
  v.resolution_cdeg = get_u16_le(&reply.data[3]);
  return v;
}

Result<std::size_t> encode_variant_reply(const VariantReply& reply, std::uint8_t status,
                                         Span<std::uint8_t> out) {
  std::uint8_t data[kVariantReplyBytes];
  data[0] = reply.accepted ? kVariantSwitched : 0x00;
  put_u16_le(&data[1], reply.angle_deg);
  put_u16_le(&data[3], reply.resolution_cdeg);
  return encode_reply(kReplyVariant, data, status, out);
}

}  // namespace hybridloc::hal::lms2xx
