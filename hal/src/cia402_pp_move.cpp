#include "hybridloc/hal/cia402_pp_move.h"

namespace hybridloc::hal::cia402 {

namespace {

std::uint32_t add_saturating(std::uint32_t a, std::uint32_t b) {
  return a > UINT32_MAX - b ? UINT32_MAX : a + b;
}

}  // namespace

const char* pp_failure_name(PpFailure f) {
  switch (f) {
    case PpFailure::kNone:
      return "none";
    case PpFailure::kAckTimeout:
      return "no set-point acknowledge (statusword bit 12)";
    case PpFailure::kMoveTimeout:
      return "target not reached in time";
    case PpFailure::kFollowingError:
      return "following error (statusword bit 13)";
    case PpFailure::kFault:
      return "drive fault";
    case PpFailure::kNotEnabled:
      return "drive left operation enabled";
  }
  return "unknown";
}

Status ProfilePositionMove::start(const PpMoveRequest& request) {
  if (running() || request.ack_timeout_ms == 0 || request.move_timeout_ms == 0)
    return Status::kInvalidArgument;
  request_ = request;
  phase_ = Phase::kWriteTarget;
  failure_ = PpFailure::kNone;
  elapsed_ms_ = 0;
  ack_wait_ms_ = 0;
  return Status::kOk;
}

void ProfilePositionMove::cancel() {
  phase_ = Phase::kIdle;
  failure_ = PpFailure::kNone;
}

bool ProfilePositionMove::running() const {
  return phase_ != Phase::kIdle && phase_ != Phase::kDone && phase_ != Phase::kFailed;
}

std::uint16_t ProfilePositionMove::base_controlword() const {
  std::uint16_t cw = kCwEnableOperation;
  if (request_.change_immediately) cw |= kCwChangeImmediately;
  if (request_.relative) cw |= kCwRelative;
  return cw;
}

PpCommand ProfilePositionMove::command() const {
  PpCommand c;
  c.target_position = request_.target_position;
  c.controlword = base_controlword();
  switch (phase_) {
    case Phase::kIdle:
      c.action = PpAction::kIdle;
      break;
    case Phase::kWriteTarget:
      c.action = PpAction::kWriteTarget;
      break;
    case Phase::kSetNewSetPoint:
      c.action = PpAction::kWriteControlword;
      c.controlword = static_cast<std::uint16_t>(c.controlword | kCwNewSetPoint);
      break;
    case Phase::kClearSetPoint:
      c.action = PpAction::kWriteControlword;
      break;
    case Phase::kWaitAck:
    case Phase::kWaitTargetReached:
      c.action = PpAction::kWaitStatusword;
      break;
    case Phase::kDone:
      c.action = PpAction::kDone;
      break;
    case Phase::kFailed:
      c.action = PpAction::kFailed;
      break;
  }
  return c;
}

void ProfilePositionMove::on_written() {
  switch (phase_) {
    case Phase::kWriteTarget:
      phase_ = Phase::kSetNewSetPoint;
      break;
    case Phase::kSetNewSetPoint:
      phase_ = Phase::kWaitAck;
      ack_wait_ms_ = 0;
      break;
    case Phase::kClearSetPoint:
      phase_ = Phase::kWaitTargetReached;
      break;
    default:
      break;  // nothing was asked to be written
  }
}

void ProfilePositionMove::fail(PpFailure why) {
  phase_ = Phase::kFailed;
  failure_ = why;
}

void ProfilePositionMove::on_statusword(std::uint16_t statusword) {
  if (!running()) return;
  const DriveState s = decode_statusword(statusword);
  if (is_fault(s)) return fail(PpFailure::kFault);
  if ((statusword & kSwFollowingError) != 0) return fail(PpFailure::kFollowingError);
  if (s != DriveState::kOperationEnabled) return fail(PpFailure::kNotEnabled);
  if (phase_ == Phase::kWaitAck && (statusword & kSwSetPointAck) != 0) {
    phase_ = Phase::kClearSetPoint;
  } else if (phase_ == Phase::kWaitTargetReached && (statusword & kSwSetPointAck) == 0 &&
             (statusword & kSwTargetReached) != 0) {
    phase_ = Phase::kDone;
  }
}

void ProfilePositionMove::on_time_passed(std::uint32_t elapsed_ms) {
  if (!running()) return;
  elapsed_ms_ = add_saturating(elapsed_ms_, elapsed_ms);
  if (phase_ == Phase::kWaitAck) {
    ack_wait_ms_ = add_saturating(ack_wait_ms_, elapsed_ms);
    if (ack_wait_ms_ >= request_.ack_timeout_ms) return fail(PpFailure::kAckTimeout);
  }
  if (elapsed_ms_ >= request_.move_timeout_ms) fail(PpFailure::kMoveTimeout);
}

Status ProfilePositionMove::status() const {
  if (phase_ == Phase::kDone) return Status::kOk;
  switch (failure_) {
    case PpFailure::kNone:
      break;
    case PpFailure::kAckTimeout:
    case PpFailure::kMoveTimeout:
      return Status::kTimeout;
    case PpFailure::kFollowingError:
    case PpFailure::kFault:
    case PpFailure::kNotEnabled:
      return Status::kDeviceFault;
  }
  return Status::kNotConverged;
}

}  // namespace hybridloc::hal::cia402
