#include "hybridloc/hal/lms2xx_scan.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::lms2xx;

namespace {

Scan g_scan;  // ~3 KiB: static storage
std::uint8_t g_buf[kLmsMaxTelegramBytes];
std::uint16_t g_words[kLmsMaxScanValues + 1];

Status decode_buffer(std::size_t n) {
  const Result<Telegram> t = decode_telegram(Span<const std::uint8_t>(g_buf, n));
  if (!t.ok()) return t.status();
  const Result<Reply> r = split_reply(t.value());
  if (!r.ok()) return r.status();
  return decode_scan(r.value(), g_scan);
}

}  // namespace

TEST_GROUP(Lms2xxScan){void setup() override{g_scan = Scan();
}
}
;

TEST(Lms2xxScan, A361ValueTelegramIs732BytesAndRoundTrips) {
  for (std::uint16_t i = 0; i < 361; ++i) g_words[i] = static_cast<std::uint16_t>(500 + 20 * i);
  const Result<std::size_t> n =
      encode_scan_reply(RangeUnit::kMillimetre, Span<const std::uint16_t>(g_words, 361), 0x00, g_buf);
  CHECK(n.ok());
  LONGS_EQUAL(732, n.value());
  LONGS_EQUAL(726, g_buf[2] | (g_buf[3] << 8));  // command + count word + 722 + status
  LONGS_EQUAL(0xB0, g_buf[4]);
  LONGS_EQUAL(0x69, g_buf[5]);  // 361 = 0x169, unit bits 01 (mm) in bits 14-15
  LONGS_EQUAL(0x41, g_buf[6]);
  CHECK(decode_buffer(n.value()) == Status::kOk);
  LONGS_EQUAL(361, g_scan.count);
  CHECK(g_scan.unit == RangeUnit::kMillimetre);
  LONGS_EQUAL(500, g_scan.values[0].range_mm);
  LONGS_EQUAL(500 + 20 * 360, g_scan.values[360].range_mm);
  CHECK(g_scan.values[360].code == RangeCode::kValid);
}

TEST(Lms2xxScan, CentimetreUnitIsConvertedToMm) {
  g_words[0] = 123;
  const std::size_t n =
      encode_scan_reply(RangeUnit::kCentimetre, Span<const std::uint16_t>(g_words, 1), 0x00, g_buf).value();
  LONGS_EQUAL(0x00, g_buf[6] >> 6);
  CHECK(decode_buffer(n) == Status::kOk);
  CHECK(g_scan.unit == RangeUnit::kCentimetre);
  LONGS_EQUAL(1230, g_scan.values[0].range_mm);
}

TEST(Lms2xxScan, FlagBitsAreSeparatedFromTheRange) {
  g_words[0] = 0x2000 | 1000;
  g_words[1] = 0xE000 | 500;
  const std::size_t n =
      encode_scan_reply(RangeUnit::kMillimetre, Span<const std::uint16_t>(g_words, 2), 0x00, g_buf).value();
  CHECK(decode_buffer(n) == Status::kOk);
  LONGS_EQUAL(1, g_scan.values[0].flags);
  LONGS_EQUAL(1000, g_scan.values[0].range_mm);
  LONGS_EQUAL(7, g_scan.values[1].flags);
  LONGS_EQUAL(500, g_scan.values[1].range_mm);
  LONGS_EQUAL(0xE000 | 500, g_scan.values[1].raw);
}

TEST(Lms2xxScan, InvalidAndBeyondRangeCodes) {
  const std::uint16_t codes[] = {0x1FF6, 0x1FF7, 0x1FF8, 0x1FF9, 0x1FFA, 0x1FFB,
                                 0x1FFC, 0x1FFD, 0x1FFE, 0x1FFF, 0x3FF7};
  const std::size_t count = sizeof(codes) / sizeof(codes[0]);
  const std::size_t n = encode_scan_reply(RangeUnit::kMillimetre, codes, 0x00, g_buf).value();
  CHECK(decode_buffer(n) == Status::kOk);
  CHECK(g_scan.values[0].code == RangeCode::kValid);
  LONGS_EQUAL(8182, g_scan.values[0].range_mm);
  CHECK(g_scan.values[1].code == RangeCode::kBeyondRange);
  LONGS_EQUAL(0, g_scan.values[1].range_mm);
  for (std::size_t i = 2; i < count - 1; ++i) {
    CHECK(g_scan.values[i].code == RangeCode::kNoValue);
    LONGS_EQUAL(0, g_scan.values[i].range_mm);
  }
  CHECK(g_scan.values[count - 1].code == RangeCode::kBeyondRange);  // flag bit set, code 0x1FF7
  LONGS_EQUAL(1, g_scan.values[count - 1].flags);
}

TEST(Lms2xxScan, StatusByteIsDecoded) {
  g_words[0] = 1;
  const std::size_t n =
      encode_scan_reply(RangeUnit::kMillimetre, Span<const std::uint16_t>(g_words, 1), 0xC2, g_buf).value();
  CHECK(decode_buffer(n) == Status::kOk);
  CHECK(g_scan.status.severity == Severity::kWarning);
  CHECK(g_scan.status.implausible);
  CHECK(g_scan.status.pollution);
}

TEST(Lms2xxScan, MalformedScanDataIsRejected) {
  // count word says 3 values, 2 are present
  const std::uint8_t short_data[6] = {0x03, 0x40, 0x01, 0x00, 0x02, 0x00};
  std::size_t n = encode_reply(kReplyScan, short_data, 0, g_buf).value();
  CHECK(decode_buffer(n) == Status::kProtocolError);
  // unit code 2
  const std::uint8_t bad_unit[4] = {0x01, 0x80, 0x01, 0x00};
  n = encode_reply(kReplyScan, bad_unit, 0, g_buf).value();
  CHECK(decode_buffer(n) == Status::kProtocolError);
  // no values
  const std::uint8_t none[2] = {0x00, 0x40};
  n = encode_reply(kReplyScan, none, 0, g_buf).value();
  CHECK(decode_buffer(n) == Status::kProtocolError);
  // not a scan reply
  n = encode_reply(kReplyStatus, bad_unit, 0, g_buf).value();
  CHECK(decode_buffer(n) == Status::kProtocolError);
}

TEST(Lms2xxScan, MoreValuesThanTheCapacityAreCountedAsOverflow) {
  static std::uint8_t data[2 + 2 * (kLmsMaxScanValues + 1)];
  const std::uint16_t count = kLmsMaxScanValues + 1;
  data[0] = static_cast<std::uint8_t>(count);
  data[1] = static_cast<std::uint8_t>(0x40 | (count >> 8));
  const std::size_t n = encode_reply(kReplyScan, data, 0, g_buf).value();
  CHECK(decode_buffer(n) == Status::kCapacityExceeded);
  CHECK(encode_scan_reply(RangeUnit::kMillimetre, Span<const std::uint16_t>(g_words, kLmsMaxScanValues + 1),
                          0, g_buf)
            .status() == Status::kInvalidArgument);
}

TEST(Lms2xxScan, WordsFromMillimetres) {
  LONGS_EQUAL(8182, scan_word_from_mm(8182, RangeUnit::kMillimetre));
  LONGS_EQUAL(0x1FF7, scan_word_from_mm(8183, RangeUnit::kMillimetre));
  LONGS_EQUAL(0x1FF7, scan_word_from_mm(0xFFFFFFFFu, RangeUnit::kMillimetre));
  LONGS_EQUAL(123, scan_word_from_mm(1234, RangeUnit::kCentimetre));
  LONGS_EQUAL(124, scan_word_from_mm(1235, RangeUnit::kCentimetre));
  LONGS_EQUAL(0xA000 | 700, scan_word_from_mm(700, RangeUnit::kMillimetre, 5));
}
