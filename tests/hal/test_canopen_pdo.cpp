#include "hybridloc/hal/canopen_pdo.h"

#include <cstring>

#include "hybridloc/hal/byte_order.h"
#include "hybridloc/hal/candump.h"
#include "hybridloc/hal/canopen.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

namespace {

using test::notation;

using test::frame;

// controlword U16 + target position I32 (RPDO), statusword U16 + position actual I32 (TPDO).
const std::uint8_t kMapping[2] = {2, 4};

}  // namespace

TEST_GROUP(CanopenPdo){};

TEST(CanopenPdo, BuildsLittleEndianFieldsInOrder) {
  const std::uint32_t values[2] = {0x003F, static_cast<std::uint32_t>(-10000)};
  STRCMP_EQUAL("205#3F00F0D8FFFF", notation(pdo_frame(rpdo_cob_id(1, 5), kMapping, values)));
}

TEST(CanopenPdo, ParsesAndSignExtends) {
  std::uint32_t values[2] = {};
  CHECK(parse_pdo(frame("185#370640E20100"), kMapping, values) == Status::kOk);
  LONGS_EQUAL(0x0637, values[0]);
  LONGS_EQUAL(123456, sign_extend(values[1], 4));
  CHECK(parse_pdo(frame("185#3706F0D8FFFF"), kMapping, values) == Status::kOk);
  LONGS_EQUAL(-10000, sign_extend(values[1], 4));
}

TEST(CanopenPdo, RoundTripOfOddMappings) {
  const std::uint8_t sizes[4] = {1, 3, 2, 1};
  const std::uint32_t in[4] = {0xAB, 0x123456, 0xBEEF, 0x7F};
  const Result<CanFrame> f = pdo_frame(0x385, sizes, in);
  CHECK(f.ok());
  LONGS_EQUAL(7, f->dlc);
  std::uint32_t out[4] = {};
  CHECK(parse_pdo(f.value(), sizes, out) == Status::kOk);
  for (int i = 0; i < 4; ++i) LONGS_EQUAL(in[i], out[i]);
  const std::uint8_t eight[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  CHECK(validate_pdo_mapping(eight) == Status::kOk);
}

TEST(CanopenPdo, ValuesAreTruncatedToTheirFieldSize) {
  const std::uint8_t sizes[1] = {1};
  const std::uint32_t in[1] = {0x1FF};
  STRCMP_EQUAL("185#FF", notation(pdo_frame(0x185, sizes, in)));
}

TEST(CanopenPdo, BadMappingsAndFramesAreRejected) {
  const std::uint8_t too_long[3] = {4, 4, 1};
  const std::uint8_t zero[1] = {0};
  const std::uint8_t five[1] = {5};
  const std::uint8_t nine_fields[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  CHECK(validate_pdo_mapping(too_long) == Status::kInvalidArgument);
  CHECK(validate_pdo_mapping(zero) == Status::kInvalidArgument);
  CHECK(validate_pdo_mapping(five) == Status::kInvalidArgument);
  CHECK(validate_pdo_mapping(nine_fields) == Status::kInvalidArgument);
  CHECK(validate_pdo_mapping(Span<const std::uint8_t>()) == Status::kInvalidArgument);
  const std::uint32_t one[1] = {0};
  CHECK(pdo_frame(0x185, kMapping, one).status() == Status::kInvalidArgument);  // count mismatch
  const std::uint32_t two[2] = {0, 0};
  CHECK(pdo_frame(0x800, kMapping, two).status() == Status::kInvalidArgument);
  std::uint32_t out[2];
  CHECK(parse_pdo(frame("185#3706"), kMapping, out) == Status::kProtocolError);            // short
  CHECK(parse_pdo(frame("185#370640E2010000"), kMapping, out) == Status::kProtocolError);  // long
  CHECK(parse_pdo(frame("185#R6"), kMapping, out) == Status::kProtocolError);
  CHECK(parse_pdo(frame("185#370640E20100"), kMapping, Span<std::uint32_t>(out, 1)) ==
        Status::kBufferTooSmall);
}

TEST(CanopenPdo, SignExtendOfEachWidth) {
  LONGS_EQUAL(-1, sign_extend(0xFF, 1));
  LONGS_EQUAL(127, sign_extend(0x7F, 1));
  LONGS_EQUAL(-32768, sign_extend(0x8000, 2));
  LONGS_EQUAL(-1, sign_extend(0xFFFFFF, 3));
  LONGS_EQUAL(-2147483647 - 1, sign_extend(0x80000000u, 4));
}
