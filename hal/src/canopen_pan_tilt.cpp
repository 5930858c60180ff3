#include "hybridloc/hal/canopen_pan_tilt.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "hybridloc/hal/canopen.h"
#include "hybridloc/hal/canopen_sdo.h"

namespace hybridloc::hal {

namespace {

using canopen::SdoAddress;
using canopen::SdoClientState;

constexpr std::size_t kMaxFramesPerService = 64;  // drained per service() call

struct ConfigWrite {
  std::uint16_t index;
  std::uint8_t size_bytes;
  bool read_back;  // an upload that must return `value`
};
// The SDO configuration sequence (values filled in by config_value()).
constexpr ConfigWrite kConfigSequence[] = {
    {cia402::kObjModesOfOperation, 1, false},    {cia402::kObjModesDisplay, 1, true},
    {cia402::kObjProfileVelocity, 4, false},     {cia402::kObjProfileAcceleration, 4, false},
    {cia402::kObjProfileDeceleration, 4, false}, {cia402::kObjProducerHeartbeatMs, 2, false},
};
constexpr std::uint8_t kConfigSteps = sizeof kConfigSequence / sizeof kConfigSequence[0];

std::uint32_t config_value(const CanopenPanTiltConfig& c, std::uint16_t index) {
  switch (index) {
    case cia402::kObjModesOfOperation:
    case cia402::kObjModesDisplay:
      return static_cast<std::uint8_t>(cia402::kModeProfilePosition);
    case cia402::kObjProfileVelocity:
      return c.profile_velocity;
    case cia402::kObjProfileAcceleration:
      return c.profile_acceleration;
    case cia402::kObjProfileDeceleration:
      return c.profile_deceleration;
    case cia402::kObjProducerHeartbeatMs:
      return c.heartbeat_ms;
    default:
      return 0;
  }
}

std::int32_t rad_to_counts(const CanopenAxisConfig& a, double rad) {
  return static_cast<std::int32_t>(std::lround(rad * a.counts_per_rad));
}

}  // namespace

CanopenPanTilt::CanopenPanTilt(CanBus& bus, const Clock& clock, const CanopenPanTiltConfig& config)
    : bus_(bus), clock_(clock), config_(config) {
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    const CanopenAxisConfig& a = config.axes[i];
    if (!canopen::valid_node_id(a.node) || !std::isfinite(a.counts_per_rad) || a.counts_per_rad == 0.0 ||
        !(a.limits.min_rad <= a.limits.max_rad) || a.home_rad < a.limits.min_rad ||
        a.home_rad > a.limits.max_rad || std::fabs(a.limits.max_rad * a.counts_per_rad) > 2.0e9 ||
        std::fabs(a.limits.min_rad * a.counts_per_rad) > 2.0e9) {
      config_status_ = Status::kInvalidArgument;
    }
    axes_[i].config = a;
    axes_[i].sdo = canopen::SdoClient(a.node, config.sdo_timeout_ms, config.sdo_retries);
    detail_[i].node = a.node;
  }
  if (config.axes[0].node == config.axes[1].node || config.sdo_timeout_ms == 0 ||
      config.profile_velocity == 0 || config.profile_acceleration == 0 || config.profile_deceleration == 0 ||
      (config.heartbeat_ms > 0 && config.heartbeat_timeout_ms <= config.heartbeat_ms)) {
    config_status_ = Status::kInvalidArgument;
  }
}

AxisLimits CanopenPanTilt::limits(PanTiltAxis axis) const {
  return config_.axes[static_cast<std::size_t>(axis)].limits;
}

bool CanopenPanTilt::busy() const {
  for (const Axis& a : axes_) {
    switch (a.phase) {
      case Phase::kWaitBoot:
      case Phase::kConfigure:
      case Phase::kEnable:
      case Phase::kMoving:
      case Phase::kDisabling:
        return true;
      default:
        break;
    }
  }
  return bus_off_ && (want_enabled_ || want_connected_) && bus_recovering_;
}

void CanopenPanTilt::axis_failed(std::size_t i, Phase phase, Status error, const char* fmt, ...) {
  Axis& a = axes_[i];
  if (a.phase == Phase::kMoving) ++status_.counters.moves_failed;
  a.pp.cancel();
  a.sdo.cancel();
  a.op = Op::kNone;
  set_phase(i, phase);
  status_.error = error;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(status_.message, sizeof status_.message, fmt, args);
  va_end(args);
}

void CanopenPanTilt::sdo_started(std::size_t i, Status started) {
  // The client was idle (cancelled or done) when a transfer is started: a refusal is our bug or a bad
  // configuration, and the axis says so instead of waiting for an answer that never comes.
  if (started != Status::kOk) {
    axis_failed(i, Phase::kFault, started, "node %u: SDO transfer refused (%s)", axes_[i].config.node,
                status_message(started));
  }
}

void CanopenPanTilt::set_phase(std::size_t i, Phase phase) {
  axes_[i].phase = phase;
  axes_[i].phase_since_us = now_us_;
  axes_[i].next_poll_us = now_us_;
}

void CanopenPanTilt::send(const CanFrame& frame) {
  if (bus_off_) return;
  const Status s = bus_.send(frame, config_.send_timeout_ms);
  if (s != Status::kOk) {
    ++status_.counters.tx_failures;
    check_bus();
  }
}

void CanopenPanTilt::pump(std::size_t i) {
  CanFrame f;
  while (axes_[i].sdo.take_frame(f)) send(f);
}

void CanopenPanTilt::start_full_bring_up(std::size_t i) {
  Axis& a = axes_[i];
  a.pp.cancel();
  a.sdo.cancel();
  a.op = Op::kNone;
  a.heartbeat_lost = false;
  a.configured = false;
  set_phase(i, Phase::kWaitBoot);
  const Result<CanFrame> nmt = canopen::nmt_frame(canopen::NmtCommand::kResetCommunication, a.config.node);
  if (nmt.ok()) send(nmt.value());
}

Status CanopenPanTilt::do_enable() {
  now_us_ = clock_.now_us();  // phases started here are timed from now, not from the last service()
  if (config_status_ != Status::kOk) return config_status_;
  want_enabled_ = true;
  want_connected_ = true;
  status_.error = Status::kOk;
  status_.message[0] = '\0';
  if (bus_off_) return Status::kOk;  // brought up after the recovery
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    Axis& a = axes_[i];
    switch (a.phase) {
      case Phase::kReady:
      case Phase::kDisabled:
      case Phase::kFault:
      case Phase::kDisabling:
        if (!a.configured) {
          start_full_bring_up(i);
          break;
        }
        a.pp.cancel();
        a.sdo.cancel();
        a.op = Op::kNone;
        a.bringup.reset();
        set_phase(i, Phase::kEnable);
        break;
      case Phase::kMoving:
      case Phase::kEnable:
        break;
      default:
        start_full_bring_up(i);
        break;
    }
  }
  update_state();
  return Status::kOk;
}

Status CanopenPanTilt::do_connect() {
  now_us_ = clock_.now_us();  // phases started here are timed from now, not from the last service()
  if (config_status_ != Status::kOk) return config_status_;
  want_connected_ = true;
  status_.error = Status::kOk;
  status_.message[0] = '\0';
  if (bus_off_) return Status::kOk;  // brought up after the recovery
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    const Phase p = axes_[i].phase;
    if (p == Phase::kOff || p == Phase::kNoResponse) start_full_bring_up(i);
  }
  update_state();
  return Status::kOk;
}

Status CanopenPanTilt::do_disable() {
  now_us_ = clock_.now_us();  // phases started here are timed from now, not from the last service()
  if (config_status_ != Status::kOk) return config_status_;
  want_enabled_ = false;
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    Axis& a = axes_[i];
    if (a.phase == Phase::kReady || a.phase == Phase::kMoving || a.phase == Phase::kEnable ||
        a.phase == Phase::kFault || a.phase == Phase::kDisabled) {
      a.pp.cancel();
      a.sdo.cancel();
      a.op = Op::kNone;
      set_phase(i, Phase::kDisabling);
    }
  }
  update_state();
  return Status::kOk;
}

Status CanopenPanTilt::do_move_to(double pan_rad, double tilt_rad) {
  now_us_ = clock_.now_us();  // phases started here are timed from now, not from the last service()
  if (config_status_ != Status::kOk) return config_status_;
  for (const Axis& a : axes_) {
    if (a.phase == Phase::kMoving || a.phase == Phase::kEnable || a.phase == Phase::kConfigure ||
        a.phase == Phase::kWaitBoot || a.phase == Phase::kDisabling) {
      return Status::kInvalidArgument;
    }
    if (a.phase != Phase::kReady) return Status::kDeviceUnavailable;
  }
  const double target[kPanTiltAxes] = {pan_rad, tilt_rad};
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    Axis& a = axes_[i];
    cia402::PpMoveRequest req;
    req.target_position = rad_to_counts(a.config, target[i]);
    req.move_timeout_ms = config_.move_timeout_ms;
    a.sdo.cancel();  // a standing poll may be under way: its answer is ignored as a mismatch
    a.op = Op::kNone;
    HL_TRY(a.pp.start(req));
    a.pp_cleanup_sent = false;
    set_phase(i, Phase::kMoving);
  }
  status_.error = Status::kOk;
  status_.message[0] = '\0';
  update_state();
  return Status::kOk;
}

Status CanopenPanTilt::do_home() {
  now_us_ = clock_.now_us();  // phases started here are timed from now, not from the last service()
  return move_to(config_.axes[0].home_rad, config_.axes[1].home_rad);
}

void CanopenPanTilt::check_bus() {
  const CanBusState bs = bus_.state();
  if (bs == CanBusState::kBusOff) enter_bus_down(false);
  if (bs == CanBusState::kClosed) enter_bus_down(true);
}

void CanopenPanTilt::enter_bus_down(bool lost) {
  if (bus_off_) {
    if (lost && !bus_lost_) {  // bus-off, then the interface went away as well
      bus_lost_ = true;
      ++status_.counters.bus_losses;
    }
    return;
  }
  bus_off_ = true;
  bus_lost_ = lost;
  bus_recovering_ = true;
  if (lost) {
    ++status_.counters.bus_losses;
  } else {
    ++status_.counters.bus_offs;
  }
  recover_at_us_ = now_us_ + config_.bus_recover_delay_ms * 1000ull;
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    if (axes_[i].phase == Phase::kMoving) ++status_.counters.moves_failed;
    axes_[i].pp.cancel();
    axes_[i].sdo.cancel();
    axes_[i].op = Op::kNone;
    if (axes_[i].phase != Phase::kOff) set_phase(i, Phase::kNoResponse);
  }
  status_.error = Status::kDeviceUnavailable;
  if (lost) {
    std::snprintf(status_.message, sizeof status_.message, "CAN interface lost (%s): reopening",
                  bus_.last_message()[0] != '\0' ? bus_.last_message() : "closed");
  } else {
    std::snprintf(status_.message, sizeof status_.message, "CAN bus-off: recovering");
  }
}

// While the bus is down: back when the bus says so, else recover() every bus_recover_delay_ms.
void CanopenPanTilt::service_bus_down() {
  const CanBusState bs = bus_.state();
  if (bs == CanBusState::kActive || bs == CanBusState::kPassive) {
    const bool was_lost = bus_lost_;
    bus_off_ = false;
    bus_lost_ = false;
    ++status_.counters.bus_recoveries;
    const bool bring_up = want_enabled_ || want_connected_;
    std::snprintf(status_.message, sizeof status_.message, "CAN bus %s%s",
                  was_lost ? "interface is back" : "recovered from bus-off",
                  bring_up ? ": bringing the axes up again" : "");
    for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
      if (bring_up) start_full_bring_up(i);
    }
    return;
  }
  if (now_us_ < recover_at_us_) return;
  recover_at_us_ = now_us_ + config_.bus_recover_delay_ms * 1000ull;
  const Status r = bus_.recover();
  bus_recovering_ = r == Status::kOk;
  if (r != Status::kOk) {
    status_.error = r;
    std::snprintf(status_.message, sizeof status_.message, "CAN %s: recovery failed: %s",
                  bus_lost_ ? "interface lost" : "bus-off",
                  bus_.last_message()[0] != '\0' ? bus_.last_message() : status_message(r));
  } else if (bus_.state() == CanBusState::kActive || bus_.state() == CanBusState::kPassive) {
    service_bus_down();  // reopened and usable at once
  }
}

void CanopenPanTilt::handle_frame(const CanFrame& frame) {
  if (frame.error) return;  // the bus has decoded it; its state is checked by the caller
  if (frame.extended || frame.remote) return;
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    Axis& a = axes_[i];
    const std::uint8_t node = a.config.node;
    if (frame.id == canopen::sdo_tx_cob_id(node)) {
      a.sdo.on_frame(frame);
    } else if (frame.id == canopen::heartbeat_cob_id(node)) {
      const Result<canopen::Heartbeat> hb = canopen::decode_heartbeat(frame);
      if (!hb.ok()) return;
      a.last_heartbeat_us = now_us_;
      if (hb->state == canopen::NmtState::kBootUp) {
        if (a.phase == Phase::kWaitBoot) {
          a.config_step = 0;
          set_phase(i, Phase::kConfigure);
        } else if (a.phase != Phase::kOff) {
          a.configured = false;
          ++status_.counters.reboots;
          const bool recover = config_.auto_recover && want_connected_;
          axis_failed(i, recover ? Phase::kConfigure : Phase::kNoResponse, Status::kDeviceFault,
                      "node %u rebooted (boot-up message)%s", node, recover ? ": bringing it up again" : "");
          a.config_step = 0;
        }
      } else if (a.heartbeat_lost) {
        a.heartbeat_lost = false;
        if (config_.auto_recover && want_connected_ && a.phase == Phase::kNoResponse) {
          a.config_step = 0;
          set_phase(i, Phase::kConfigure);
        }
      }
    } else if (frame.id == canopen::emcy_cob_id(node)) {
      const Result<canopen::Emcy> e = canopen::decode_emcy(frame);
      if (!e.ok()) return;
      ++status_.counters.emcy_received;
      detail_[i].last_emcy_code = e->code;
      status_.axes[i].fault_code = e->code;
      if (e->code != canopen::kEmcyNoError) {
        status_.error = Status::kDeviceFault;
        std::snprintf(status_.message, sizeof status_.message,
                      "node %u: EMCY 0x%04X (%s), error register 0x%02X", node, e->code,
                      canopen::emcy_code_name(e->code), e->error_register);
      }
    }
  }
}

void CanopenPanTilt::on_sdo_result(std::size_t i) {
  Axis& a = axes_[i];
  CanopenAxisStatus& st = detail_[i];
  const std::uint8_t node = a.config.node;
  const SdoClientState s = a.sdo.state();
  const SdoAddress addr = a.sdo.address();
  const Op op = a.op;
  const std::uint32_t value = a.sdo.value();
  a.op = Op::kNone;
  if (s == SdoClientState::kTimedOut) {
    pump(i);  // the final abort frame
    ++status_.counters.sdo_timeouts;
    axis_failed(i, Phase::kNoResponse, Status::kTimeout, "node %u does not answer (SDO timeout on 0x%04X)",
                node, addr.index);
    return;
  }
  if (s == SdoClientState::kAborted) {
    ++status_.counters.sdo_aborts;
    st.last_abort_code = a.sdo.abort_code();
    axis_failed(i, Phase::kFault, Status::kDeviceFault, "node %u: SDO abort 0x%08X on 0x%04X:%u: %s", node,
                a.sdo.abort_code(), addr.index, addr.subindex, canopen::sdo_abort_text(a.sdo.abort_code()));
    return;
  }
  if (s == SdoClientState::kFailed) {
    axis_failed(i, Phase::kFault, Status::kProtocolError, "node %u: invalid SDO answer on 0x%04X", node,
                addr.index);
    return;
  }
  a.sdo.cancel();  // done: back to idle
  if (op == Op::kReadStatus) {
    st.statusword = static_cast<std::uint16_t>(value);
    st.drive_state = cia402::decode_statusword(st.statusword);
  } else if (op == Op::kReadPosition) {
    st.position_counts = static_cast<std::int32_t>(value);
    status_.axes[i].position_rad = static_cast<double>(st.position_counts) / a.config.counts_per_rad;
  }
  switch (a.phase) {
    case Phase::kConfigure: {
      const ConfigWrite& w = kConfigSequence[a.config_step];
      if (w.read_back && value != config_value(config_, w.index)) {
        axis_failed(i, Phase::kFault, Status::kDeviceFault,
                    "node %u: mode of operation did not change to Profile Position (0x6061 = %d)", node,
                    static_cast<int>(static_cast<std::int8_t>(value)));
        return;
      }
      if (++a.config_step >= kConfigSteps) {
        const Result<CanFrame> start = canopen::nmt_frame(canopen::NmtCommand::kStart, node);
        if (start.ok()) send(start.value());
        a.last_heartbeat_us = now_us_;
        a.bringup.reset();
        a.configured = true;
        set_phase(i, want_enabled_ ? Phase::kEnable : Phase::kDisabled);
      }
      break;
    }
    case Phase::kEnable:
      if (op == Op::kReadStatus) {
        const cia402::BringUpCommand cmd = a.bringup.on_statusword(st.statusword);
        if (cmd.action == cia402::BringUpAction::kDone) {
          ++status_.counters.bring_ups;
          set_phase(i, Phase::kReady);
        } else if (cmd.action == cia402::BringUpAction::kFailed) {
          axis_failed(i, Phase::kFault, a.bringup.status(), "node %u: enable failed in state '%s' (%s)", node,
                      cia402::drive_state_name(a.bringup.state()), status_message(a.bringup.status()));
        } else if (cmd.action == cia402::BringUpAction::kSendControlword) {
          a.op = Op::kWriteControlword;
          sdo_started(i, a.sdo.start_download(SdoAddress{cia402::kObjControlword, 0}, cmd.controlword, 2));
        } else {
          a.next_poll_us = now_us_ + 10000;  // the drive moves by itself: look again soon
        }
      }
      break;
    case Phase::kMoving:
      if (op == Op::kPpWrite) {
        a.pp.on_written();
      } else if (op == Op::kReadStatus) {
        a.pp.on_statusword(st.statusword);
      }
      break;
    case Phase::kDisabling:
      if (op == Op::kWriteControlword) {
        set_phase(i, Phase::kDisabled);
      }
      break;
    case Phase::kReady:
      if (op == Op::kReadStatus && st.drive_state != cia402::DriveState::kOperationEnabled) {
        axis_failed(i, Phase::kFault, Status::kDeviceFault,
                    "node %u: drive left operation enabled (%s), last EMCY 0x%04X (%s)", node,
                    cia402::drive_state_name(st.drive_state), st.last_emcy_code,
                    canopen::emcy_code_name(st.last_emcy_code));
      }
      break;
    default:
      break;
  }
}

void CanopenPanTilt::start_next_transfer(std::size_t i) {
  Axis& a = axes_[i];
  switch (a.phase) {
    case Phase::kWaitBoot:
      if (now_us_ - a.phase_since_us >= config_.boot_timeout_ms * 1000ull) {
        axis_failed(i, Phase::kNoResponse, Status::kTimeout,
                    "node %u does not answer (no boot-up after reset)", a.config.node);
      }
      return;
    case Phase::kConfigure: {
      const ConfigWrite& w = kConfigSequence[a.config_step];
      a.op = Op::kConfig;
      const SdoAddress addr{w.index, 0};
      if (w.read_back) {
        sdo_started(i, a.sdo.start_upload(addr));
      } else {
        sdo_started(i, a.sdo.start_download(addr, config_value(config_, w.index), w.size_bytes));
      }
      return;
    }
    case Phase::kEnable:
      if (now_us_ < a.next_poll_us) return;
      a.op = Op::kReadStatus;
      sdo_started(i, a.sdo.start_upload(SdoAddress{cia402::kObjStatusword, 0}));
      return;
    case Phase::kMoving: {
      const cia402::PpCommand cmd = a.pp.command();
      switch (cmd.action) {
        case cia402::PpAction::kWriteTarget:
          a.op = Op::kPpWrite;
          sdo_started(i, a.sdo.start_download(SdoAddress{cia402::kObjTargetPosition, 0},
                                              static_cast<std::uint32_t>(cmd.target_position), 4));
          return;
        case cia402::PpAction::kWriteControlword:
          a.op = Op::kPpWrite;
          sdo_started(i, a.sdo.start_download(SdoAddress{cia402::kObjControlword, 0}, cmd.controlword, 2));
          return;
        case cia402::PpAction::kWaitStatusword:
          a.read_position_next = !a.read_position_next;
          a.op = a.read_position_next ? Op::kReadPosition : Op::kReadStatus;
          sdo_started(i, a.sdo.start_upload(SdoAddress{
                             a.read_position_next ? cia402::kObjPositionActual : cia402::kObjStatusword, 0}));
          return;
        case cia402::PpAction::kDone:
          ++status_.counters.moves_done;
          a.pp.cancel();
          set_phase(i, Phase::kReady);
          a.read_position_next = false;
          a.op = Op::kReadPosition;  // the final position
          sdo_started(i, a.sdo.start_upload(SdoAddress{cia402::kObjPositionActual, 0}));
          return;
        case cia402::PpAction::kFailed: {
          const cia402::PpFailure why = a.pp.failure();
          const bool fault = why == cia402::PpFailure::kFault || why == cia402::PpFailure::kFollowingError ||
                             why == cia402::PpFailure::kNotEnabled;
          const std::uint16_t cw = cmd.controlword;
          axis_failed(i, fault ? Phase::kFault : Phase::kReady, a.pp.status(),
                      "node %u: move failed: %s, last EMCY 0x%04X (%s)", a.config.node,
                      cia402::pp_failure_name(why), detail_[i].last_emcy_code,
                      canopen::emcy_code_name(detail_[i].last_emcy_code));
          // Leave the set-point bit low.
          a.op = Op::kWriteControlword;
          sdo_started(i, a.sdo.start_download(SdoAddress{cia402::kObjControlword, 0}, fault ? 0u : cw, 2));
          return;
        }
        case cia402::PpAction::kIdle:
          set_phase(i, Phase::kReady);
          return;
      }
      return;
    }
    case Phase::kDisabling:
      a.op = Op::kWriteControlword;
      sdo_started(i, a.sdo.start_download(SdoAddress{cia402::kObjControlword, 0}, cia402::kCwShutdown, 2));
      return;
    case Phase::kReady:
    case Phase::kDisabled:
    case Phase::kFault:
      if (now_us_ < a.next_poll_us) return;
      a.read_position_next = !a.read_position_next;
      if (!a.read_position_next) a.next_poll_us = now_us_ + config_.status_poll_ms * 1000ull;
      a.op = a.read_position_next ? Op::kReadStatus : Op::kReadPosition;
      sdo_started(i, a.sdo.start_upload(SdoAddress{
                         a.read_position_next ? cia402::kObjStatusword : cia402::kObjPositionActual, 0}));
      return;
    case Phase::kOff:
    case Phase::kNoResponse:
      return;
  }
}

void CanopenPanTilt::step_axis(std::size_t i) {
  Axis& a = axes_[i];
  // Heartbeat supervision while the node should be producing.
  const bool supervised = a.phase == Phase::kEnable || a.phase == Phase::kReady ||
                          a.phase == Phase::kMoving || a.phase == Phase::kDisabling ||
                          a.phase == Phase::kDisabled || a.phase == Phase::kFault;
  detail_[i].heartbeat_ok = supervised && config_.heartbeat_ms > 0 &&
                            now_us_ - a.last_heartbeat_us < config_.heartbeat_timeout_ms * 1000ull;
  status_.axes[i].link_ok = detail_[i].heartbeat_ok;
  if (supervised && config_.heartbeat_ms > 0 && !detail_[i].heartbeat_ok) {
    ++status_.counters.heartbeat_losses;
    axis_failed(i, Phase::kNoResponse, Status::kTimeout, "node %u: heartbeat lost (none for %u ms)",
                a.config.node, static_cast<unsigned>(config_.heartbeat_timeout_ms));
    a.heartbeat_lost = true;
    return;
  }
  if (a.sdo.busy()) {
    pump(i);
    return;
  }
  if (a.op != Op::kNone) on_sdo_result(i);
  if (!a.sdo.busy() && a.op == Op::kNone) start_next_transfer(i);
  pump(i);
}

void CanopenPanTilt::update_state() {
  PanTiltState s = PanTiltState::kOff;
  bool any_starting = false, any_moving = false, any_disabled = false, any_fault = false, any_lost = false;
  bool all_ready = true;
  for (const Axis& a : axes_) {
    any_starting |= a.phase == Phase::kWaitBoot || a.phase == Phase::kConfigure || a.phase == Phase::kEnable;
    any_moving |= a.phase == Phase::kMoving;
    any_disabled |= a.phase == Phase::kDisabled || a.phase == Phase::kDisabling;
    any_fault |= a.phase == Phase::kFault;
    any_lost |= a.phase == Phase::kNoResponse;
    all_ready &= a.phase == Phase::kReady;
  }
  if (bus_off_) {
    s = bus_lost_ ? PanTiltState::kBusLost : PanTiltState::kBusOff;
  } else if (any_lost) {
    s = PanTiltState::kNoResponse;
  } else if (any_fault) {
    s = PanTiltState::kFault;
  } else if (any_starting) {
    s = PanTiltState::kStarting;
  } else if (any_moving) {
    s = PanTiltState::kMoving;
  } else if (all_ready) {
    s = PanTiltState::kReady;
  } else if (any_disabled) {
    s = PanTiltState::kDisabled;
  }
  status_.state = s;
}

Status CanopenPanTilt::do_service(std::uint32_t timeout_ms) {
  if (config_status_ != Status::kOk) return config_status_;
  const std::uint64_t now = clock_.now_us();
  if (!time_started_) {
    time_started_ = true;
    last_time_us_ = now;
  }
  now_us_ = now;
  Status result = Status::kOk;
  CanFrame frame;
  for (std::size_t n = 0; n < kMaxFramesPerService; ++n) {
    const Status r = bus_.receive(&frame, n == 0 ? timeout_ms : 0);
    if (r == Status::kTimeout) break;
    if (r != Status::kOk) {
      result = r;
      break;
    }
    if (!bus_off_) handle_frame(frame);  // while down, the axes are brought up afresh afterwards
  }
  check_bus();
  now_us_ = clock_.now_us();
  // SDO and state-machine time.
  const std::uint64_t elapsed_us = now_us_ - last_time_us_;
  const std::uint32_t elapsed_ms = static_cast<std::uint32_t>(elapsed_us / 1000u);
  last_time_us_ += static_cast<std::uint64_t>(elapsed_ms) * 1000u;
  if (bus_off_) service_bus_down();
  if (bus_off_) {
    update_state();
    return result;
  }
  for (std::size_t i = 0; i < kPanTiltAxes; ++i) {
    Axis& a = axes_[i];
    if (elapsed_ms > 0) {
      a.sdo.on_time_passed(elapsed_ms);
      if (a.phase == Phase::kEnable) a.bringup.on_time_passed(elapsed_ms);
      if (a.phase == Phase::kMoving) a.pp.on_time_passed(elapsed_ms);
    }
    step_axis(i);
  }
  update_state();
  return result;
}

}  // namespace hybridloc::hal
