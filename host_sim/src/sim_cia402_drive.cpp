// One simulated CiA 402 drive: NMT slave, SDO server, device control, Profile Position motion.
#include "hybridloc/sim/sim_cia402_drive.h"

#include <algorithm>
#include <cmath>

#include "hybridloc/hal/canopen_sdo.h"

namespace hybridloc::sim {

namespace {

using hal::CanFrame;
using hal::canopen::NmtCommand;
using hal::canopen::NmtState;
using hal::cia402::DriveState;
namespace co = hal::canopen;
namespace ds = hal::cia402;

constexpr std::uint16_t kObjDeviceType = 0x1000;
constexpr std::uint16_t kObjErrorRegister = 0x1001;
constexpr std::uint32_t kDeviceTypeCia402 = 0x00020192;  // CiA 402 servo drive
constexpr std::uint16_t kEmcyFollowingError = 0x8611;
constexpr std::uint16_t kEmcyReset = 0x0000;
constexpr double kMotionStepS = 0.001;  // motion integration sub-step
constexpr double kPositionToleranceCounts = 0.5;

double sign(double x) {
  return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

}  // namespace

SimCia402Drive::SimCia402Drive(const SimCia402Config& config) : config_(config) {
  position_ = config.initial_position;
  target_ = static_cast<std::int32_t>(std::lround(position_));
  reset_application();
}

void SimCia402Drive::push(const Result<CanFrame>& frame) {
  if (!frame.ok()) return;
  if (out_count_ == kOutCapacity) {
    ++out_overflows_;
    return;
  }
  out_[(out_head_ + out_count_) % kOutCapacity] = frame.value();
  ++out_count_;
}

bool SimCia402Drive::take_frame(CanFrame& out) {
  if (out_count_ == 0) return false;
  out = out_[out_head_];
  out_head_ = (out_head_ + 1) % kOutCapacity;
  --out_count_;
  return true;
}

void SimCia402Drive::reset_application() {
  controlword_ = 0;
  mode_ = 0;
  mode_display_ = 0;
  target_written_ = 0;
  velocity_limit_ = config_.default_velocity;
  acceleration_ = config_.default_acceleration;
  deceleration_ = config_.default_acceleration;
  error_register_ = 0;
  state_ = DriveState::kSwitchOnDisabled;
  fault_reaction_pending_ = false;
  following_error_ = false;
  set_point_ack_ = false;
  moving_ = false;
  velocity_ = 0.0;
  target_ = static_cast<std::int32_t>(std::lround(position_));
}

void SimCia402Drive::reset_communication(std::uint64_t now_us) {
  heartbeat_ms_ = 0;
  nmt_ = NmtState::kBootUp;
  booting_ = true;
  boot_due_us_ = now_us + config_.boot_time_us;
}

void SimCia402Drive::power_on(std::uint64_t now_us) {
  reset_application();
  reset_communication(now_us);
}

void SimCia402Drive::reboot(std::uint64_t now_us) {
  out_count_ = 0;
  power_on(now_us);
}

std::uint16_t SimCia402Drive::statusword() const {
  std::uint16_t flags = 0x0200;  // remote
  if (!moving_) flags |= ds::kSwTargetReached;
  if (set_point_ack_) flags |= ds::kSwSetPointAck;
  if (following_error_) flags |= ds::kSwFollowingError;
  return ds::encode_statusword(state_, flags);
}

void SimCia402Drive::enter_fault(std::uint16_t emcy_code, std::uint8_t error_register) {
  state_ = DriveState::kFaultReactionActive;
  fault_reaction_pending_ = true;
  moving_ = false;
  velocity_ = 0.0;
  set_point_ack_ = false;
  error_register_ = error_register;
  push(co::emcy_frame(config_.node, emcy_code, error_register));
  ++counters_.emcy_sent;
}

void SimCia402Drive::inject_following_error(std::uint64_t now_us) {
  (void)now_us;
  following_error_ = true;
  enter_fault(kEmcyFollowingError, 0x21);  // generic + device profile specific
}

void SimCia402Drive::inject_fault(std::uint16_t emcy_code, std::uint64_t now_us) {
  (void)now_us;
  enter_fault(emcy_code, 0x01);
}

void SimCia402Drive::on_controlword(std::uint16_t cw) {
  const std::uint16_t prev = controlword_;
  controlword_ = cw;
  const ds::ControlwordCommand command = ds::decode_controlword_command(cw);
  const bool shutdown = command == ds::ControlwordCommand::kShutdown;
  const bool switch_on = command == ds::ControlwordCommand::kSwitchOn;
  const bool enable = command == ds::ControlwordCommand::kEnableOperation;
  const bool disable_voltage = command == ds::ControlwordCommand::kDisableVoltage;
  const bool quick_stop = command == ds::ControlwordCommand::kQuickStop;
  switch (state_) {
    case DriveState::kSwitchOnDisabled:
      if (shutdown) state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kReadyToSwitchOn:
      if (switch_on)
        state_ = DriveState::kSwitchedOn;
      else if (enable)
        state_ = DriveState::kOperationEnabled;  // 3 + 4 at once, as drives allow
      else if (disable_voltage || quick_stop)
        state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kSwitchedOn:
      if (enable)
        state_ = DriveState::kOperationEnabled;
      else if (shutdown)
        state_ = DriveState::kReadyToSwitchOn;
      else if (disable_voltage || quick_stop)
        state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kOperationEnabled:
      if (switch_on)
        state_ = DriveState::kSwitchedOn;
      else if (shutdown)
        state_ = DriveState::kReadyToSwitchOn;
      else if (disable_voltage)
        state_ = DriveState::kSwitchOnDisabled;
      else if (quick_stop)
        state_ = DriveState::kQuickStopActive;
      break;
    case DriveState::kQuickStopActive:
      if (disable_voltage) state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kFault:
      if (command == ds::ControlwordCommand::kFaultReset && (prev & ds::kCwFaultReset) == 0) {
        state_ = DriveState::kSwitchOnDisabled;
        following_error_ = false;
        error_register_ = 0;
        push(co::emcy_frame(config_.node, kEmcyReset, 0));
        ++counters_.emcy_sent;
      }
      break;
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kFaultReactionActive:
    case DriveState::kUnknown:
      break;
  }
  if (state_ != DriveState::kOperationEnabled) {
    moving_ = false;
    velocity_ = 0.0;
    set_point_ack_ = false;
    return;
  }
  // Profile Position set-point handshake.
  if ((cw & ds::kCwNewSetPoint) == 0) {
    set_point_ack_ = false;
  } else if ((prev & ds::kCwNewSetPoint) == 0 && mode_display_ == ds::kModeProfilePosition) {
    const bool relative = (cw & ds::kCwRelative) != 0;
    target_ = relative ? target_ + target_written_ : target_written_;
    moving_ = std::fabs(target_ - position_) > kPositionToleranceCounts || std::fabs(velocity_) > 0;
    set_point_ack_ = true;
    ++counters_.set_points;
  }
}

void SimCia402Drive::sdo_abort(std::uint16_t index, std::uint8_t subindex, std::uint32_t code) {
  push(co::sdo_abort_frame(config_.node, co::SdoAddress{index, subindex}, code,
                           co::SdoDirection::kServerToClient));
  ++counters_.sdo_aborts_sent;
}

void SimCia402Drive::on_sdo(const CanFrame& frame) {
  const Result<co::SdoRequest> req = co::decode_sdo_request(frame, config_.node);
  if (!req.ok() || sdo_silent_ || nmt_ == NmtState::kStopped || booting_) {
    ++counters_.sdo_ignored;
    return;
  }
  ++counters_.sdo_requests;
  const co::SdoRequest& r = req.value();
  if (r.kind == co::SdoRequestKind::kAbort) return;  // the client gave up: nothing to forget
  const co::SdoAddress a = r.address;
  if (abort_code_ != 0 && a.index == abort_index_) return sdo_abort(a.index, a.subindex, abort_code_);
  // Objects: size in bytes, writable, current value.
  std::uint8_t size = 0;
  bool writable = false;
  std::uint32_t value = 0;
  switch (a.index) {
    case kObjDeviceType:
      size = 4, value = kDeviceTypeCia402;
      break;
    case kObjErrorRegister:
      size = 1, value = error_register_;
      break;
    case ds::kObjProducerHeartbeatMs:
      size = 2, writable = true, value = heartbeat_ms_;
      break;
    case ds::kObjControlword:
      size = 2, writable = true, value = controlword_;
      break;
    case ds::kObjStatusword:
      size = 2, value = statusword();
      break;
    case ds::kObjModesOfOperation:
      size = 1, writable = true, value = static_cast<std::uint8_t>(mode_);
      break;
    case ds::kObjModesDisplay:
      size = 1, value = static_cast<std::uint8_t>(mode_display_);
      break;
    case ds::kObjPositionActual:
      size = 4, value = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(position_)));
      break;
    case ds::kObjTargetPosition:
      size = 4, writable = true, value = static_cast<std::uint32_t>(target_written_);
      break;
    case ds::kObjProfileVelocity:
      size = 4, writable = true, value = velocity_limit_;
      break;
    case ds::kObjProfileAcceleration:
      size = 4, writable = true, value = acceleration_;
      break;
    case ds::kObjProfileDeceleration:
      size = 4, writable = true, value = deceleration_;
      break;
    default:
      return sdo_abort(a.index, a.subindex, co::kSdoAbortNoObject);
  }
  if (a.subindex != 0) return sdo_abort(a.index, a.subindex, co::kSdoAbortNoSubindex);
  if (r.kind == co::SdoRequestKind::kUpload) {
    push(co::sdo_upload_response(config_.node, a, value, size));
    return;
  }
  if (!writable) return sdo_abort(a.index, a.subindex, co::kSdoAbortReadOnly);
  if (r.size_bytes != size) return sdo_abort(a.index, a.subindex, co::kSdoAbortLengthMismatch);
  const std::uint32_t v = r.value;
  switch (a.index) {
    case ds::kObjProducerHeartbeatMs:
      heartbeat_ms_ = static_cast<std::uint16_t>(v);
      break;
    case ds::kObjControlword:
      break;  // applied after the acknowledge is queued (below)
    case ds::kObjModesOfOperation: {
      const auto mode = static_cast<std::int8_t>(v);
      if (mode != 0 && mode != ds::kModeProfilePosition) {
        return sdo_abort(a.index, a.subindex, co::kSdoAbortInvalidValue);
      }
      mode_ = mode;
      if (!ignore_mode_change_) mode_display_ = mode;
      break;
    }
    case ds::kObjTargetPosition:
      target_written_ = static_cast<std::int32_t>(v);
      break;
    case ds::kObjProfileVelocity:
    case ds::kObjProfileAcceleration:
    case ds::kObjProfileDeceleration:
      if (v == 0) return sdo_abort(a.index, a.subindex, co::kSdoAbortValueTooLow);
      if (a.index == ds::kObjProfileVelocity) velocity_limit_ = v;
      if (a.index == ds::kObjProfileAcceleration) acceleration_ = v;
      if (a.index == ds::kObjProfileDeceleration) deceleration_ = v;
      break;
    default:
      break;
  }
  push(co::sdo_download_ack(config_.node, a));
  if (a.index == ds::kObjControlword) on_controlword(static_cast<std::uint16_t>(v));
}

void SimCia402Drive::on_nmt(NmtCommand command, std::uint64_t now_us) {
  switch (command) {
    case NmtCommand::kStart:
      if (!booting_) nmt_ = NmtState::kOperational;
      break;
    case NmtCommand::kStop:
      if (!booting_) nmt_ = NmtState::kStopped;
      break;
    case NmtCommand::kEnterPreOperational:
      if (!booting_) nmt_ = NmtState::kPreOperational;
      break;
    case NmtCommand::kResetNode:
      out_count_ = 0;
      reset_application();
      reset_communication(now_us);
      break;
    case NmtCommand::kResetCommunication:
      out_count_ = 0;
      reset_communication(now_us);
      break;
  }
}

void SimCia402Drive::on_frame(const CanFrame& frame, std::uint64_t now_us) {
  if (frame.error || frame.extended || frame.remote) return;
  if (frame.id == co::kCobNmt) {
    const Result<co::NmtRequest> n = co::decode_nmt(frame);
    if (!n.ok() || (n->node != 0 && n->node != config_.node)) return;
    ++counters_.frames_in;
    on_nmt(n->command, now_us);
    return;
  }
  if (frame.id == co::sdo_rx_cob_id(config_.node)) {
    ++counters_.frames_in;
    on_sdo(frame);
  }
}

void SimCia402Drive::integrate(double dt) {
  if (!moving_) return;
  const double vmax = std::max<double>(1.0, velocity_limit_);
  const double acc = std::max<double>(1.0, acceleration_);
  const double dec = std::max<double>(1.0, deceleration_);
  const double d = target_ - position_;
  if (std::fabs(d) <= kPositionToleranceCounts && std::fabs(velocity_) <= dec * dt) {
    position_ = target_;
    velocity_ = 0.0;
    moving_ = false;
    return;
  }
  const double dir = sign(d);
  // The fastest speed from which the drive can still stop at the target.
  const double v_stop = std::sqrt(2.0 * dec * std::fabs(d));
  const double v_des = dir * std::min(vmax, v_stop);
  const bool speeding_up = sign(v_des) == sign(velocity_) && std::fabs(v_des) > std::fabs(velocity_);
  const double limit = (speeding_up || velocity_ == 0.0 ? acc : dec) * dt;
  velocity_ += std::clamp(v_des - velocity_, -limit, limit);
  position_ += velocity_ * dt;
  if (sign(target_ - position_) != dir && std::fabs(velocity_) <= 2.0 * dec * dt + 1.0) {
    position_ = target_;  // crossed the target at a crawl: arrived
    velocity_ = 0.0;
    moving_ = false;
  }
}

void SimCia402Drive::step(std::uint64_t now_us) {
  if (!stepped_) {
    stepped_ = true;
    last_step_us_ = now_us;
    next_heartbeat_us_ = now_us;
  }
  if (booting_ && now_us >= boot_due_us_) {
    booting_ = false;
    push(co::heartbeat_frame(config_.node, NmtState::kBootUp));
    ++counters_.boot_ups_sent;
    nmt_ = NmtState::kPreOperational;
    next_heartbeat_us_ = now_us + heartbeat_ms_ * 1000ull;
  }
  if (fault_reaction_pending_) {
    fault_reaction_pending_ = false;
    state_ = DriveState::kFault;
  }
  if (now_us > last_step_us_) {
    double left_s = static_cast<double>(now_us - last_step_us_) * 1e-6;
    int guard = 0;
    while (left_s > 1e-9 && guard++ < 100000) {
      const double dt = std::min(kMotionStepS, left_s);
      integrate(dt);
      left_s -= dt;
    }
    last_step_us_ = now_us;
  }
  if (!booting_ && heartbeat_ms_ > 0 && !heartbeat_paused_ && now_us >= next_heartbeat_us_) {
    push(co::heartbeat_frame(config_.node, nmt_));
    ++counters_.heartbeats_sent;
    next_heartbeat_us_ += heartbeat_ms_ * 1000ull;
    if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + heartbeat_ms_ * 1000ull;
  } else if (heartbeat_ms_ == 0 || heartbeat_paused_) {
    next_heartbeat_us_ = now_us + heartbeat_ms_ * 1000ull;
  }
}

}  // namespace hybridloc::sim
