#include "hybridloc/hal/cia402.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc::hal::cia402;

TEST_GROUP(Cia402){};

TEST(Cia402, EachStateFromATypicalStatusword) {
  CHECK(decode_statusword(0x0000) == DriveState::kNotReadyToSwitchOn);
  CHECK(decode_statusword(0x0250) == DriveState::kSwitchOnDisabled);
  CHECK(decode_statusword(0x0231) == DriveState::kReadyToSwitchOn);
  CHECK(decode_statusword(0x0233) == DriveState::kSwitchedOn);
  CHECK(decode_statusword(0x0237) == DriveState::kOperationEnabled);
  CHECK(decode_statusword(0x0217) == DriveState::kQuickStopActive);
  CHECK(decode_statusword(0x021F) == DriveState::kFaultReactionActive);
  CHECK(decode_statusword(0x0218) == DriveState::kFault);
}

TEST(Cia402, StatuswordOfTheSdoVectorIsOperationEnabledAndTargetReached) {
  CHECK(decode_statusword(0x0637) == DriveState::kOperationEnabled);
  CHECK((0x0637 & kSwTargetReached) != 0);
  CHECK((0x0637 & kSwSetPointAck) == 0);
}

TEST(Cia402, BitsOutsideTheMasksDoNotChangeTheState) {
  CHECK(decode_statusword(0xFF90) == DriveState::kNotReadyToSwitchOn);                  // bits 4, 7, 8-15 set
  CHECK(decode_statusword(0x0040 | 0x0020 | 0x0010) == DriveState::kSwitchOnDisabled);  // bit 5 ignored here
  CHECK(decode_statusword(0x0027 | 0x0010 | 0x0080 | 0x3C00) == DriveState::kOperationEnabled);
  CHECK(decode_statusword(0x0008 | 0x0020) == DriveState::kFault);  // bit 5 is outside fault's mask
}

TEST(Cia402, PatternsMatchingNoStateAreUnknown) {
  CHECK(decode_statusword(0x0001) == DriveState::kUnknown);
  CHECK(decode_statusword(0x0041) == DriveState::kUnknown);
  CHECK(decode_statusword(0x0003) == DriveState::kUnknown);
}

TEST(Cia402, StateNames) {
  STRCMP_EQUAL("operation enabled", drive_state_name(DriveState::kOperationEnabled));
  STRCMP_EQUAL("fault", drive_state_name(DriveState::kFault));
  STRCMP_EQUAL("switch on disabled", drive_state_name(DriveState::kSwitchOnDisabled));
  STRCMP_EQUAL("unknown", drive_state_name(DriveState::kUnknown));
}
