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

TEST(Cia402, EncodedStatuswordDecodesToTheSameStateWhateverTheFlags) {
  const DriveState states[] = {DriveState::kNotReadyToSwitchOn,  DriveState::kSwitchOnDisabled,
                               DriveState::kReadyToSwitchOn,     DriveState::kSwitchedOn,
                               DriveState::kOperationEnabled,    DriveState::kQuickStopActive,
                               DriveState::kFaultReactionActive, DriveState::kFault};
  const std::uint16_t flag_sets[] = {0x0000, 0x0200, 0x0200 | kSwTargetReached, 0xFFFF,
                                     kSwSetPointAck | kSwFollowingError | kSwWarning};
  for (const DriveState s : states) {
    for (const std::uint16_t f : flag_sets) {
      const std::uint16_t sw = encode_statusword(s, f);
      CHECK_TEXT(decode_statusword(sw) == s, drive_state_name(s));
      CHECK_EQUAL(f & 0xFF80, sw & 0xFF80);  // the flags above the state bits survive
    }
  }
  // The vector of the SDO read (protocols.md): operation enabled, remote, target reached.
  CHECK_EQUAL(0x0637, encode_statusword(DriveState::kOperationEnabled, 0x0200 | kSwTargetReached));
  CHECK_EQUAL(0x0240, encode_statusword(DriveState::kSwitchOnDisabled, 0x0200));
  CHECK_EQUAL(0x0008, encode_statusword(DriveState::kFault, 0));
  CHECK(decode_statusword(encode_statusword(DriveState::kUnknown, 0x0200)) != DriveState::kOperationEnabled);
}

TEST(Cia402, ControlwordCommandsDecodeAndRoundTripTheConstants) {
  CHECK(decode_controlword_command(kCwShutdown) == ControlwordCommand::kShutdown);
  CHECK(decode_controlword_command(kCwSwitchOn) == ControlwordCommand::kSwitchOn);
  CHECK(decode_controlword_command(kCwEnableOperation) == ControlwordCommand::kEnableOperation);
  CHECK(decode_controlword_command(kCwDisableVoltage) == ControlwordCommand::kDisableVoltage);
  CHECK(decode_controlword_command(0x0002) == ControlwordCommand::kQuickStop);
  CHECK(decode_controlword_command(kCwFaultReset) == ControlwordCommand::kFaultReset);
  CHECK(decode_controlword_command(kCwFaultReset | kCwEnableOperation) == ControlwordCommand::kFaultReset);
  // Profile position bits (4-6, 8) do not change the command.
  CHECK(decode_controlword_command(kCwEnableOperation | kCwNewSetPoint | kCwChangeImmediately | kCwHalt) ==
        ControlwordCommand::kEnableOperation);
  CHECK(decode_controlword_command(kCwShutdown | 0x0008) == ControlwordCommand::kShutdown);
  STRCMP_EQUAL("enable operation", controlword_command_name(ControlwordCommand::kEnableOperation));
}
