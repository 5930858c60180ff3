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

// Bits 0-3, 5 and 6: the ones that define the state.
constexpr std::uint16_t kStateBits = 0x006F;

}  // namespace

std::uint16_t encode_statusword(DriveState state, std::uint16_t flags) {
  std::uint16_t pattern = 0;
  switch (state) {
    case DriveState::kNotReadyToSwitchOn:
      pattern = 0x00;
      break;
    case DriveState::kSwitchOnDisabled:
      pattern = 0x40;
      break;
    case DriveState::kReadyToSwitchOn:
      pattern = 0x31;
      break;
    case DriveState::kSwitchedOn:
      pattern = 0x33;
      break;
    case DriveState::kOperationEnabled:
      pattern = 0x37;
      break;
    case DriveState::kQuickStopActive:
      pattern = 0x17;
      break;
    case DriveState::kFaultReactionActive:
      pattern = 0x1F;
      break;
    case DriveState::kFault:
      pattern = 0x08;
      break;
    case DriveState::kUnknown:
      break;
  }
  const std::uint16_t keep = static_cast<std::uint16_t>(flags & ~kStateBits);
  if (state == DriveState::kUnknown) return keep;
  return static_cast<std::uint16_t>((keep & ~0x0010u) | pattern);
}

ControlwordCommand decode_controlword_command(std::uint16_t controlword) {
  if ((controlword & kCwFaultReset) != 0) return ControlwordCommand::kFaultReset;
  if ((controlword & 0x02) == 0) return ControlwordCommand::kDisableVoltage;
  if ((controlword & 0x04) == 0) return ControlwordCommand::kQuickStop;
  if ((controlword & 0x01) == 0) return ControlwordCommand::kShutdown;
  if ((controlword & 0x08) == 0) return ControlwordCommand::kSwitchOn;
  return ControlwordCommand::kEnableOperation;
}

const char* controlword_command_name(ControlwordCommand command) {
  switch (command) {
    case ControlwordCommand::kDisableVoltage:
      return "disable voltage";
    case ControlwordCommand::kQuickStop:
      return "quick stop";
    case ControlwordCommand::kShutdown:
      return "shutdown";
    case ControlwordCommand::kSwitchOn:
      return "switch on";
    case ControlwordCommand::kEnableOperation:
      return "enable operation";
    case ControlwordCommand::kFaultReset:
      return "fault reset";
  }
  return "unknown";
}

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
