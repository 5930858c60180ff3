#include "hybridloc/hal/cia402.h"

namespace hybridloc::hal::cia402 {

namespace {

struct StatePattern {
  std::uint16_t mask;
  std::uint16_t value;
  DriveState state;
};

constexpr StatePattern kPatterns[] = {
    {0x4F, 0x00, DriveState::kNotReadyToSwitchOn},  {0x4F, 0x40, DriveState::kSwitchOnDisabled},
    {0x6F, 0x21, DriveState::kReadyToSwitchOn},     {0x6F, 0x23, DriveState::kSwitchedOn},
    {0x6F, 0x27, DriveState::kOperationEnabled},    {0x6F, 0x07, DriveState::kQuickStopActive},
    {0x4F, 0x0F, DriveState::kFaultReactionActive}, {0x4F, 0x08, DriveState::kFault},
};

}  // namespace

DriveState decode_statusword(std::uint16_t statusword) {
  for (const StatePattern& p : kPatterns) {
    if ((statusword & p.mask) == p.value) return p.state;
  }
  return DriveState::kUnknown;
}

const char* drive_state_name(DriveState state) {
  switch (state) {
    case DriveState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
    case DriveState::kUnknown:
      break;
  }
  return "unknown";
}

}  // namespace hybridloc::hal::cia402
