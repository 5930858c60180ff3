#include "hybridloc/hal/can_frame.h"

#include <cstdint>
#include <cstdio>

#include "hybridloc/hal/codec_counters.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

void check_bytes(const std::uint8_t* expected, const std::uint8_t* actual, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (expected[i] != actual[i]) {
      char msg[64];
      std::snprintf(msg, sizeof msg, "byte %zu: expected %02X, got %02X", i, expected[i], actual[i]);
      FAIL(msg);
    }
  }
}

}  // namespace

TEST_GROUP(CanFrame){};

TEST(CanFrame, StandardFrameRecordLayoutIsLinuxCanFrame) {
  const std::uint8_t data[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  const Result<CanFrame> f = make_can_frame(0x123, data);
  CHECK(f.ok());
  std::uint8_t rec[kCanRecordBytes];
  CHECK(encode_can_record(f.value(), rec) == Status::kOk);
  const std::uint8_t expected[16] = {0x23, 0x01, 0x00, 0x00, 0x04, 0, 0, 0,
                                     0xDE, 0xAD, 0xBE, 0xEF, 0,    0, 0, 0};
  check_bytes(expected, rec, 16);
}

TEST(CanFrame, ExtendedFrameSetsEffFlag) {
  const std::uint8_t data[2] = {0x01, 0x02};
  const Result<CanFrame> f = make_can_frame(0x12345678, data, true);
  CHECK(f.ok());
  std::uint8_t rec[kCanRecordBytes];
  CHECK(encode_can_record(f.value(), rec) == Status::kOk);
  const std::uint8_t expected[16] = {0x78, 0x56, 0x34, 0x92, 0x02, 0, 0, 0, 0x01, 0x02, 0, 0, 0, 0, 0, 0};
  check_bytes(expected, rec, 16);
  const Result<CanFrame> back = decode_can_record(rec);
  CHECK(back.ok());
  CHECK(back->extended);
  LONGS_EQUAL(0x12345678, back->id);
  CHECK(back.value() == f.value());
}

TEST(CanFrame, RemoteFrameSetsRtrFlagAndCarriesNoData) {
  const Result<CanFrame> f = make_remote_frame(0x705, 1);
  CHECK(f.ok());
  std::uint8_t rec[kCanRecordBytes];
  CHECK(encode_can_record(f.value(), rec) == Status::kOk);
  const std::uint8_t expected[16] = {0x05, 0x07, 0x00, 0x40, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  check_bytes(expected, rec, 16);
  rec[8] = 0xAA;  // data in a remote record is dropped
  const Result<CanFrame> back = decode_can_record(rec);
  CHECK(back.ok());
  CHECK(back->remote);
  LONGS_EQUAL(1, back->dlc);
  LONGS_EQUAL(0, back->data[0]);
}

TEST(CanFrame, ErrorFrameSetsErrFlag) {
  CanFrame f;
  f.error = true;
  f.id = 0x40;
  f.dlc = 8;
  std::uint8_t rec[kCanRecordBytes];
  CHECK(encode_can_record(f, rec) == Status::kOk);
  LONGS_EQUAL(0x40, rec[0]);
  LONGS_EQUAL(0x20, rec[3]);
  const Result<CanFrame> back = decode_can_record(rec);
  CHECK(back.ok());
  CHECK(back->error);
  CHECK_FALSE(back->extended);
  LONGS_EQUAL(0x40, back->id);
}

TEST(CanFrame, RoundTripOfManyFrames) {
  for (std::uint32_t id = 0; id <= 0x7FF; id += 0x55) {
    for (std::uint8_t len = 0; len <= 8; ++len) {
      std::uint8_t data[8];
      for (std::uint8_t i = 0; i < len; ++i) data[i] = static_cast<std::uint8_t>(id + i * 37);
      const Result<CanFrame> f = make_can_frame(id, Span<const std::uint8_t>(data, len));
      CHECK(f.ok());
      std::uint8_t rec[kCanRecordBytes];
      CHECK(encode_can_record(f.value(), rec) == Status::kOk);
      const Result<CanFrame> back = decode_can_record(rec);
      CHECK(back.ok());
      CHECK(back.value() == f.value());
    }
  }
}

TEST(CanFrame, PaddingBytesAreIgnoredAndDataPastLengthDropped) {
  std::uint8_t rec[16] = {0x23, 0x01, 0, 0, 0x02, 0xFF, 0xFF, 0xFF, 0x11, 0x22, 0x33, 0x44, 0, 0, 0, 0};
  const Result<CanFrame> f = decode_can_record(rec);
  CHECK(f.ok());
  LONGS_EQUAL(2, f->dlc);
  LONGS_EQUAL(0x22, f->data[1]);
  LONGS_EQUAL(0, f->data[2]);
}

TEST(CanFrame, BadRecordsAreRejected) {
  std::uint8_t rec[16] = {0x23, 0x01, 0, 0, 0x02};
  CHECK(decode_can_record(Span<const std::uint8_t>(rec, 15)).status() == Status::kProtocolError);
  rec[4] = 9;  // length above 8
  CHECK(decode_can_record(rec).status() == Status::kProtocolError);
  rec[4] = 2;
  rec[1] = 0x08;  // 0x823 without the EFF flag
  CHECK(decode_can_record(rec).status() == Status::kProtocolError);
  rec[1] = 0x01;
  rec[3] = 0x60;  // remote and error at once
  CHECK(decode_can_record(rec).status() == Status::kProtocolError);
}

TEST(CanFrame, BadFramesAreNotMade) {
  const std::uint8_t nine[9] = {};
  CHECK(make_can_frame(0x123, nine).status() == Status::kInvalidArgument);
  CHECK(make_can_frame(0x800, Span<const std::uint8_t>()).status() == Status::kInvalidArgument);
  CHECK(make_can_frame(0x20000000, Span<const std::uint8_t>(), true).status() == Status::kInvalidArgument);
  CHECK(make_remote_frame(0x123, 9).status() == Status::kInvalidArgument);
  std::uint8_t small[8];
  CanFrame f;
  CHECK(encode_can_record(f, small) == Status::kBufferTooSmall);
}

TEST(CanFrame, EqualityLooksOnlyAtBytesWithinLength) {
  CanFrame a;
  a.id = 0x10;
  a.dlc = 1;
  a.data[0] = 7;
  CanFrame b = a;
  b.data[5] = 9;
  CHECK(a == b);
  b.data[0] = 8;
  CHECK(a != b);
}

TEST(CanFrame, CodecCountersCountAndPassResultsThrough) {
  CodecCounters c;
  CHECK(c.note(decode_can_record(Span<const std::uint8_t>()).status()) == Status::kProtocolError);
  const std::uint8_t rec[16] = {0x23, 0x01};
  CHECK(c.note(decode_can_record(rec).status()) == Status::kOk);
  LONGS_EQUAL(1, c.ok);
  LONGS_EQUAL(1, c.rejected);
  CHECK(c.last_error == Status::kProtocolError);
}
