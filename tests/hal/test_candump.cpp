#include "hybridloc/hal/candump.h"

#include <cstring>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

Span<const char> text(const char* s) {
  return Span<const char>(s, std::strlen(s));
}

// Parses `s`, formats the frame again and expects the same text.
void check_round_trip(const char* s) {
  const Result<CanFrame> f = parse_can_frame_text(text(s));
  CHECK_TEXT(f.ok(), s);
  char out[kCandumpLineCapacity];
  const Result<std::size_t> n = format_can_frame_text(f.value(), out);
  CHECK(n.ok());
  STRCMP_EQUAL(s, out);
  LONGS_EQUAL(std::strlen(s), n.value());
}

}  // namespace

TEST_GROUP(Candump){};

TEST(Candump, FormatsTheCandumpLogLine) {
  CandumpRecord r;
  r.stamp_us = 1436509052249713ull;
  std::strcpy(r.iface, "can0");
  const std::uint8_t data[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  r.frame = make_can_frame(0x123, data).value();
  char out[kCandumpLineCapacity];
  const Result<std::size_t> n = format_candump_line(r, out);
  CHECK(n.ok());
  STRCMP_EQUAL("(1436509052.249713) can0 123#DEADBEEF", out);
}

TEST(Candump, ParsesTheCandumpLogLine) {
  const Result<CandumpRecord> r = parse_candump_line(text("(1436509052.249713) can0 123#DEADBEEF\n"));
  CHECK(r.ok());
  CHECK(r->stamp_us == 1436509052249713ull);
  STRCMP_EQUAL("can0", r->iface);
  LONGS_EQUAL(0x123, r->frame.id);
  LONGS_EQUAL(4, r->frame.dlc);
  LONGS_EQUAL(0xEF, r->frame.data[3]);
  CHECK_FALSE(r->frame.extended);
}

TEST(Candump, LineRoundTripPadsMicroseconds) {
  CandumpRecord r;
  r.stamp_us = 5;
  std::strcpy(r.iface, "vcan0");
  r.frame = make_remote_frame(0x1ABCDEF, 0, true).value();
  char out[kCandumpLineCapacity];
  CHECK(format_candump_line(r, out).ok());
  STRCMP_EQUAL("(0.000005) vcan0 01ABCDEF#R", out);
  const Result<CandumpRecord> back = parse_candump_line(text(out));
  CHECK(back.ok());
  CHECK(back->stamp_us == 5);
  CHECK(back->frame == r.frame);
}

TEST(Candump, RemoteExtendedErrorAndEmptyFramesRoundTrip) {
  check_round_trip("123#R");
  check_round_trip("123#R5");
  check_round_trip("12345678#0102");
  check_round_trip("20000040#0000000000000000");
  check_round_trip("7FF#");
  check_round_trip("000#0105");
  check_round_trip("1FFFFFFF#0011223344556677");
}

TEST(Candump, ExtendedAndErrorIdentifiersAreRecognised) {
  const Result<CanFrame> ext = parse_can_frame_text(text("00000123#11"));
  CHECK(ext.ok());
  CHECK(ext->extended);
  LONGS_EQUAL(0x123, ext->id);
  const Result<CanFrame> err = parse_can_frame_text(text("20000004#0004000000000000"));
  CHECK(err.ok());
  CHECK(err->error);
  CHECK_FALSE(err->extended);
  LONGS_EQUAL(0x004, err->id);
  const Result<CanFrame> rtr = parse_can_frame_text(text("123#R"));
  CHECK(rtr.ok());
  CHECK(rtr->remote);
  LONGS_EQUAL(0, rtr->dlc);
}

TEST(Candump, LowerCaseAndDotSeparatorsAreAccepted) {
  const Result<CanFrame> a = parse_can_frame_text(text("1ab#de.ad.be.ef"));
  const Result<CanFrame> b = parse_can_frame_text(text("1AB#DEADBEEF"));
  CHECK(a.ok() && b.ok());
  CHECK(a.value() == b.value());
}

TEST(Candump, TextEndsAtTheFirstZeroByte) {
  const char buf[] = "123#0102";  // span includes the terminating zero
  const Result<CanFrame> f = parse_can_frame_text(buf);
  CHECK(f.ok());
  LONGS_EQUAL(2, f->dlc);
}

TEST(Candump, MalformedTextIsAParseError) {
  const char* bad[] = {
      "",         "123",         "12#00",       "1234#00",
      "800#00",   "123#0",       "123#0G",      "123##100",
      "123#R9",   "123#RX",      "123#R55",     "123#..00",
      "123#00.",  "E0000000#00", "40000123#00", "123#001122334455667788",
      "123#00 x", " 123#00",     "2000000G#00", "20000040#R",
  };
  for (const char* s : bad) CHECK_TEXT(parse_can_frame_text(text(s)).status() == Status::kParseError, s);
}

TEST(Candump, MalformedLinesAreAParseError) {
  const char* bad[] = {
      "1436509052.249713 can0 123#00",
      "(1436509052.24971) can0 123#00",
      "(1436509052.249713)can0 123#00",
      "(1436509052.249713) can0",
      "(1436509052.249713)  123#00",
      "(.249713) can0 123#00",
      "(1436509052.249713) abcdefghijklmnop 123#00",  // 16 characters: too long
      "(99999999999999999999.000000) can0 123#00",    // overflows 64-bit microseconds
      "(1.000000) e\r 514#",                          // control character in the name (found by fuzzing)
  };
  for (const char* s : bad) CHECK_TEXT(parse_candump_line(text(s)).status() == Status::kParseError, s);
  CHECK(parse_candump_line(text("(1.000000) abcdefghijklmno 123#00\r\n")).ok());  // 15 characters fit
}

TEST(Candump, SmallBuffersAreReportedNotOverrun) {
  const std::uint8_t data[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  const CanFrame f = make_can_frame(0x123, data).value();
  char out[12];  // "123#DEADBEEF" needs 13 with the zero
  std::memset(out, 'x', sizeof out);
  CHECK(format_can_frame_text(f, out).status() == Status::kBufferTooSmall);
  char exact[13];
  CHECK(format_can_frame_text(f, exact).ok());
  STRCMP_EQUAL("123#DEADBEEF", exact);
}

TEST(Candump, InvalidFramesAndNamesAreNotFormatted) {
  CanFrame f;
  f.id = 0x800;  // standard id out of range
  char out[kCandumpLineCapacity];
  CHECK(format_can_frame_text(f, out).status() == Status::kInvalidArgument);
  CandumpRecord r;
  CHECK(format_candump_line(r, out).status() == Status::kInvalidArgument);  // empty interface name
  std::strcpy(r.iface, "can 0");
  CHECK(format_candump_line(r, out).status() == Status::kInvalidArgument);
}
