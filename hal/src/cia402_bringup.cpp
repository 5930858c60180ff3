#include "hybridloc/hal/cia402_bringup.h"

namespace hybridloc::hal::cia402 {

namespace {

std::uint32_t add_saturating(std::uint32_t a, std::uint32_t b) {
  return a > UINT32_MAX - b ? UINT32_MAX : a + b;
}

}  // namespace

DriveBringUp::DriveBringUp(std::uint32_t state_timeout_ms) : state_timeout_ms_(state_timeout_ms) {}

void DriveBringUp::reset() {
  *this = DriveBringUp(state_timeout_ms_);
}

void DriveBringUp::fail(Status why) {
  if (failure_ == Status::kOk) failure_ = why;
}

Status DriveBringUp::status() const {
  if (failure_ != Status::kOk) return failure_;
  return state_ == DriveState::kOperationEnabled ? Status::kOk : Status::kNotConverged;
}

BringUpCommand DriveBringUp::on_statusword(std::uint16_t statusword) {
  const DriveState s = decode_statusword(statusword);
  if (s != state_) {
    state_ = s;
    time_in_state_ms_ = 0;
    if (s != DriveState::kFault) fault_phase_ = FaultPhase::kClear;
  }
  BringUpCommand cmd;
  if (failure_ != Status::kOk) {
    cmd.action = BringUpAction::kFailed;
    cmd.controlword = last_controlword_;
    return cmd;
  }
  cmd.action = BringUpAction::kSendControlword;
  switch (s) {
    case DriveState::kSwitchOnDisabled:
      cmd.controlword = kCwShutdown;
      break;
    case DriveState::kReadyToSwitchOn:
      cmd.controlword = kCwSwitchOn;
      break;
    case DriveState::kSwitchedOn:
      cmd.controlword = kCwEnableOperation;
      break;
    case DriveState::kQuickStopActive:
      cmd.controlword = kCwDisableVoltage;
      break;
    case DriveState::kOperationEnabled:
      cmd.action = BringUpAction::kDone;
      cmd.controlword = kCwEnableOperation;
      break;
    case DriveState::kFault:
      switch (fault_phase_) {
        case FaultPhase::kClear:
          cmd.controlword = kCwDisableVoltage;  // bit 7 low first: the reset needs a rising edge
          fault_phase_ = FaultPhase::kSet;
          break;
        case FaultPhase::kSet:
          if (fault_resets_ >= kCia402MaxFaultResets) {
            fail(Status::kDeviceFault);
            cmd.action = BringUpAction::kFailed;
            cmd.controlword = kCwDisableVoltage;
            break;
          }
          cmd.controlword = kCwFaultReset;
          ++fault_resets_;
          since_reset_edge_ms_ = 0;
          fault_phase_ = FaultPhase::kWaitAfterSet;
          break;
        case FaultPhase::kWaitAfterSet:
          if (since_reset_edge_ms_ >= kCia402FaultResetWaitMs) {
            cmd.controlword = kCwDisableVoltage;
            fault_phase_ = FaultPhase::kSet;
          } else {
            cmd.action = BringUpAction::kWait;
            cmd.controlword = kCwFaultReset;
          }
          break;
      }
      break;
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kFaultReactionActive:
    case DriveState::kUnknown:
      cmd.action = BringUpAction::kWait;
      cmd.controlword = last_controlword_;
      break;
  }
  if (cmd.action == BringUpAction::kSendControlword) last_controlword_ = cmd.controlword;
  return cmd;
}

void DriveBringUp::on_time_passed(std::uint32_t elapsed_ms) {
  time_in_state_ms_ = add_saturating(time_in_state_ms_, elapsed_ms);
  since_reset_edge_ms_ = add_saturating(since_reset_edge_ms_, elapsed_ms);
  if (state_ != DriveState::kFault && state_ != DriveState::kOperationEnabled &&
      time_in_state_ms_ >= state_timeout_ms_) {
    fail(Status::kTimeout);
  }
}

}  // namespace hybridloc::hal::cia402
