#include "hybridloc/hal/can_error.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

CanFrame error_frame(std::uint32_t class_bits, std::uint8_t controller = 0) {
  CanFrame f;
  f.error = true;
  f.id = class_bits;
  f.dlc = 8;
  f.data[1] = controller;
  return f;
}

}  // namespace

TEST_GROUP(CanError){};

TEST(CanError, BusOffIsReported) {
  const Result<CanErrorInfo> e = decode_can_error(error_frame(0x40));
  CHECK(e.ok());
  CHECK(e->bus_off);
  CHECK_FALSE(e->restarted);
  CHECK_FALSE(e->passive);
  CHECK_FALSE(e->rx_overflow);
}

TEST(CanError, ControllerOverflowsWarningsAndPassive) {
  CHECK(decode_can_error(error_frame(0x04, 0x01))->rx_overflow);
  CHECK(decode_can_error(error_frame(0x04, 0x02))->tx_overflow);
  CHECK(decode_can_error(error_frame(0x04, 0x04))->warning);
  CHECK(decode_can_error(error_frame(0x04, 0x08))->warning);
  CHECK(decode_can_error(error_frame(0x04, 0x10))->passive);
  CHECK(decode_can_error(error_frame(0x04, 0x20))->passive);
  const CanErrorInfo e = decode_can_error(error_frame(0x04, 0x01)).value();
  CHECK_FALSE(e.tx_overflow || e.warning || e.passive || e.bus_off);
  LONGS_EQUAL(0x01, e.controller);
}

TEST(CanError, RestartedIsReported) {
  const CanErrorInfo e = decode_can_error(error_frame(0x100)).value();
  CHECK(e.restarted);
  CHECK_FALSE(e.bus_off);
}

TEST(CanError, ControllerByteCountsOnlyWithTheControllerClass) {
  const CanErrorInfo e = decode_can_error(error_frame(0x40, 0x30)).value();
  CHECK(e.bus_off);
  CHECK_FALSE(e.passive);
  LONGS_EQUAL(0, e.controller);
}

TEST(CanError, FromALinuxRecord) {
  const std::uint8_t rec[16] = {0x44, 0x00, 0x00, 0x20, 0x08, 0, 0, 0, 0x00, 0x20, 0, 0, 0, 0, 0, 0};
  const Result<CanFrame> f = decode_can_record(rec);
  CHECK(f.ok());
  const CanErrorInfo e = decode_can_error(f.value()).value();
  CHECK(e.bus_off);
  CHECK(e.passive);
  LONGS_EQUAL(0x44, e.class_bits);
}

TEST(CanError, DataFramesAreNotErrorFrames) {
  CanFrame f;
  f.id = 0x40;
  CHECK(decode_can_error(f).status() == Status::kInvalidArgument);
}
