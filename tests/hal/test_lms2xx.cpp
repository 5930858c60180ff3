#include "hybridloc/hal/lms2xx.h"

#include <cstdio>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::lms2xx;

namespace {

void check_bytes(const std::uint8_t* expected, std::size_t expected_n, const std::uint8_t* actual,
                 std::size_t actual_n) {
  LONGS_EQUAL(expected_n, actual_n);
  for (std::size_t i = 0; i < expected_n && i < actual_n; ++i) {
    if (expected[i] != actual[i]) {
      char msg[64];
      std::snprintf(msg, sizeof msg, "byte %zu: expected %02X, got %02X", i, expected[i], actual[i]);
      FAIL(msg);
    }
  }
}

Request mode_request(Mode m) {
  Request r;
  r.kind = RequestKind::kChangeMode;
  r.mode = m;
  return r;
}

Request simple_request(RequestKind k) {
  Request r;
  r.kind = k;
  return r;
}

Request variant_request(std::uint16_t angle, std::uint16_t res) {
  Request r;
  r.kind = RequestKind::kSetVariant;
  r.angle_deg = angle;
  r.resolution_cdeg = res;
  return r;
}

struct Vector {
  Request request;
  std::uint8_t bytes[16];
  std::size_t n;
};

// The request telegrams of reference/protocols.md, CRC included.
const Vector kVectors[] = {
    {mode_request(Mode::kStreamAllValues), {0x02, 0x00, 0x02, 0x00, 0x20, 0x24, 0x34, 0x08}, 8},
    {mode_request(Mode::kValuesOnRequest), {0x02, 0x00, 0x02, 0x00, 0x20, 0x25, 0x35, 0x08}, 8},
    {mode_request(Mode::kBaud9600), {0x02, 0x00, 0x02, 0x00, 0x20, 0x42, 0x52, 0x08}, 8},
    {mode_request(Mode::kBaud19200), {0x02, 0x00, 0x02, 0x00, 0x20, 0x41, 0x51, 0x08}, 8},
    {mode_request(Mode::kBaud38400), {0x02, 0x00, 0x02, 0x00, 0x20, 0x40, 0x50, 0x08}, 8},
    {mode_request(Mode::kBaud500000), {0x02, 0x00, 0x02, 0x00, 0x20, 0x48, 0x58, 0x08}, 8},
    {simple_request(RequestKind::kRequestStatus), {0x02, 0x00, 0x01, 0x00, 0x31, 0x15, 0x12}, 7},
    {simple_request(RequestKind::kReset), {0x02, 0x00, 0x01, 0x00, 0x10, 0x34, 0x12}, 7},
    {simple_request(RequestKind::kRequestScan), {0x02, 0x00, 0x02, 0x00, 0x30, 0x01, 0x31, 0x18}, 8},
    {variant_request(180, 50), {0x02, 0x00, 0x05, 0x00, 0x3b, 0xb4, 0x00, 0x32, 0x00, 0x3b, 0x1f}, 11},
    {variant_request(180, 100), {0x02, 0x00, 0x05, 0x00, 0x3b, 0xb4, 0x00, 0x64, 0x00, 0x97, 0x49}, 11},
};

}  // namespace

TEST_GROUP(Lms2xx){};

TEST(Lms2xx, RequestTelegramsMatchTheVectorsByteForByte) {
  for (const Vector& v : kVectors) {
    std::uint8_t out[32];
    const Result<std::size_t> n = encode_request(v.request, out);
    CHECK(n.ok());
    check_bytes(v.bytes, v.n, out, n.value());
  }
}

TEST(Lms2xx, CrcOfTheVectors) {
  for (const Vector& v : kVectors) {
    const std::uint16_t crc = crc16(Span<const std::uint8_t>(v.bytes, v.n - 2));
    LONGS_EQUAL(v.bytes[v.n - 2] | (v.bytes[v.n - 1] << 8), crc);
  }
  LONGS_EQUAL(0, crc16(Span<const std::uint8_t>()));
}

TEST(Lms2xx, ScannerSideDecodesEveryVector) {
  for (const Vector& v : kVectors) {
    const Result<Telegram> t = decode_telegram(Span<const std::uint8_t>(v.bytes, v.n));
    CHECK(t.ok());
    LONGS_EQUAL(kAddressToScanner, t->address);
    const Result<Request> r = decode_request(t.value());
    CHECK(r.ok());
    CHECK(r->kind == v.request.kind);
    if (r->kind == RequestKind::kChangeMode) CHECK(r->mode == v.request.mode);
    if (r->kind == RequestKind::kSetVariant) {
      LONGS_EQUAL(v.request.angle_deg, r->angle_deg);
      LONGS_EQUAL(v.request.resolution_cdeg, r->resolution_cdeg);
    }
  }
}

TEST(Lms2xx, BadTelegramsAreRejected) {
  std::uint8_t t[8] = {0x02, 0x00, 0x02, 0x00, 0x20, 0x24, 0x34, 0x08};
  t[5] = 0x25;  // payload changed, CRC not
  CHECK(decode_telegram(t).status() == Status::kCrcError);
  t[5] = 0x24;
  CHECK(decode_telegram(Span<const std::uint8_t>(t, 7)).status() == Status::kProtocolError);  // length says 8
  t[0] = 0x03;
  CHECK(decode_telegram(t).status() == Status::kProtocolError);
  const std::uint8_t zero_len[6] = {0x02, 0x00, 0x00, 0x00, 0x00, 0x00};
  CHECK(decode_telegram(zero_len).status() == Status::kProtocolError);
}

TEST(Lms2xx, RequestsWithWrongDataAreRejectedOnTheScannerSide) {
  std::uint8_t out[16];
  const std::uint8_t bad_mode[1] = {0x26};
  const std::size_t n = encode_telegram(kAddressToScanner, kCmdChangeMode, bad_mode, out).value();
  CHECK(decode_request(decode_telegram(Span<const std::uint8_t>(out, n)).value()).status() ==
        Status::kProtocolError);
  const std::uint8_t scan_arg[1] = {0x05};
  const std::size_t m = encode_telegram(kAddressToScanner, kCmdRequestScan, scan_arg, out).value();
  CHECK(decode_request(decode_telegram(Span<const std::uint8_t>(out, m)).value()).status() ==
        Status::kProtocolError);
  const std::size_t k =
      encode_telegram(kAddressFromScanner, kCmdReset, Span<const std::uint8_t>(), out).value();
  CHECK(decode_request(decode_telegram(Span<const std::uint8_t>(out, k)).value()).status() ==
        Status::kProtocolError);
}

TEST(Lms2xx, UnsupportedVariantsAndModesAreNotEncoded) {
  std::uint8_t out[32];
  CHECK(encode_request(variant_request(180, 25), out).status() == Status::kInvalidArgument);
  CHECK(encode_request(variant_request(90, 50), out).status() == Status::kInvalidArgument);
  CHECK(encode_request(mode_request(static_cast<Mode>(0x00)), out).status() == Status::kInvalidArgument);
  std::uint8_t tiny[7];
  CHECK(encode_request(simple_request(RequestKind::kRequestScan), tiny).status() == Status::kBufferTooSmall);
}

TEST(Lms2xx, VariantValueCounts) {
  LONGS_EQUAL(361, variant_value_count(180, 50));
  LONGS_EQUAL(181, variant_value_count(180, 100));
  LONGS_EQUAL(401, variant_value_count(100, 25));
  LONGS_EQUAL(201, variant_value_count(100, 50));
  LONGS_EQUAL(0, variant_value_count(180, 25));
}

TEST(Lms2xx, BaudOfModes) {
  LONGS_EQUAL(9600, mode_baud(Mode::kBaud9600));
  LONGS_EQUAL(19200, mode_baud(Mode::kBaud19200));
  LONGS_EQUAL(38400, mode_baud(Mode::kBaud38400));
  LONGS_EQUAL(500000, mode_baud(Mode::kBaud500000));
  LONGS_EQUAL(0, mode_baud(Mode::kStreamAllValues));
}

TEST(Lms2xx, StatusByteFlags) {
  CHECK(decode_status_byte(0x00).severity == Severity::kNone);
  CHECK(decode_status_byte(0x01).severity == Severity::kInfo);
  CHECK(decode_status_byte(0x02).severity == Severity::kWarning);
  CHECK(decode_status_byte(0x03).severity == Severity::kError);
  const DeviceStatus fatal = decode_status_byte(0x44);
  CHECK(fatal.severity == Severity::kFatal);
  CHECK(fatal.implausible);
  CHECK_FALSE(fatal.pollution);
  const DeviceStatus dirty = decode_status_byte(0x81);
  CHECK(dirty.pollution);
  CHECK_FALSE(dirty.implausible);
  CHECK(decode_status_byte(0x05).severity == Severity::kUnknown);
}

TEST(Lms2xx, ReplyEncodeSplitRoundTrip) {
  std::uint8_t out[32];
  const std::uint8_t data[2] = {0xAB, 0xCD};
  const Result<std::size_t> n = encode_reply(0xB1, data, 0x82, out);
  CHECK(n.ok());
  LONGS_EQUAL(10, n.value());
  LONGS_EQUAL(0x80, out[1]);
  LONGS_EQUAL(4, out[2]);  // command + 2 data + status
  const Result<Telegram> t = decode_telegram(Span<const std::uint8_t>(out, n.value()));
  CHECK(t.ok());
  const Result<Reply> r = split_reply(t.value());
  CHECK(r.ok());
  LONGS_EQUAL(0xB1, r->command);
  LONGS_EQUAL(2, r->data.size());
  LONGS_EQUAL(0xCD, r->data[1]);
  CHECK(r->status.severity == Severity::kWarning);
  CHECK(r->status.pollution);
  CHECK(encode_reply(0x31, data, 0, out).status() == Status::kInvalidArgument);  // not a reply command
}

TEST(Lms2xx, RequestsAreNotReplies) {
  const Vector& v = kVectors[0];
  const Telegram t = decode_telegram(Span<const std::uint8_t>(v.bytes, v.n)).value();
  CHECK(split_reply(t).status() == Status::kProtocolError);
}

TEST(Lms2xx, VariantReplyRoundTrip) {
  std::uint8_t out[32];
  VariantReply v;
  v.accepted = true;
  v.angle_deg = 180;
  v.resolution_cdeg = 50;
  const Result<std::size_t> n = encode_variant_reply(v, 0x00, out);
  CHECK(n.ok());
  const std::uint8_t expected_head[10] = {0x02, 0x80, 0x07, 0x00, 0xBB, 0x01, 0xB4, 0x00, 0x32, 0x00};
  check_bytes(expected_head, 10, out, 10);
  const Reply r = split_reply(decode_telegram(Span<const std::uint8_t>(out, n.value())).value()).value();
  const Result<VariantReply> back = decode_variant_reply(r);
  CHECK(back.ok());
  CHECK(back->accepted);
  LONGS_EQUAL(180, back->angle_deg);
  LONGS_EQUAL(50, back->resolution_cdeg);
}

TEST(Lms2xx, ModeChangeReply) {
  std::uint8_t out[32];
  const std::uint8_t ok[1] = {0x00};
  const std::uint8_t refused[1] = {0x01};
  std::size_t n = encode_reply(kReplyChangeMode, ok, 0x10, out).value();
  Reply r = split_reply(decode_telegram(Span<const std::uint8_t>(out, n)).value()).value();
  CHECK(decode_mode_change_reply(r)->accepted);
  n = encode_reply(kReplyChangeMode, refused, 0x10, out).value();
  r = split_reply(decode_telegram(Span<const std::uint8_t>(out, n)).value()).value();
  CHECK_FALSE(decode_mode_change_reply(r)->accepted);
  LONGS_EQUAL(1, decode_mode_change_reply(r)->code);
  CHECK(decode_variant_reply(r).status() == Status::kProtocolError);
}

TEST(Lms2xx, LongestTelegramFitsAndLongerIsRefused) {
  static std::uint8_t data[kLmsMaxLengthField];
  static std::uint8_t out[kLmsMaxTelegramBytes + 8];
  const Result<std::size_t> n =
      encode_telegram(0x80, 0xB0, Span<const std::uint8_t>(data, kLmsMaxLengthField - 1), out);
  CHECK(n.ok());
  LONGS_EQUAL(kLmsMaxTelegramBytes, n.value());
  CHECK(decode_telegram(Span<const std::uint8_t>(out, n.value())).ok());
  CHECK(encode_telegram(0x80, 0xB0, data, out).status() == Status::kInvalidArgument);
}
