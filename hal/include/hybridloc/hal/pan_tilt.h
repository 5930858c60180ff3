// PanTilt: the camera's two-axis mount. Angles in radians in the mount frame: pan about the robot's
// z axis (positive counter-clockwise seen from above), tilt about the camera's y axis (positive up);
// 0/0 looks straight ahead. Non-blocking: enable(), connect(), move_to(), home() and disable() start work
// that service() carries on; poll busy() and status() from a loop that calls service(timeout_ms). Public
// methods check their arguments; implementations override the private virtuals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"

namespace hybridloc::hal {

enum class PanTiltAxis : std::uint8_t { kPan = 0, kTilt = 1 };
inline constexpr std::size_t kPanTiltAxes = 2;
inline constexpr std::size_t kPanTiltMessageCapacity = 128;  // status message, bytes incl. the zero

struct AxisLimits {
  double min_rad = 0.0;
  double max_rad = 0.0;
};

enum class PanTiltState : std::uint8_t {
  kOff,         // never enabled
  kStarting,    // bring-up under way (reset, boot-up, configuration, enable)
  kReady,       // both axes enabled and standing
  kMoving,      // a move is under way
  kDisabled,    // both axes configured, power stage off
  kFault,       // a drive reported a fault, aborted an SDO, or a move failed: see message
  kNoResponse,  // a node stopped answering (SDO timeout, heartbeat lost, no boot-up)
  kBusOff,      // the CAN bus is bus-off; recovery is under way
  kBusLost,     // the CAN interface went away (unplugged, link down); reopened when it returns
};
const char* pan_tilt_state_name(PanTiltState state);

// What every mount reports of one axis. Protocol detail (CANopen node, CiA 402 statusword and
// state, SDO abort codes) belongs to the implementation (CanopenPanTilt::canopen_axis()).
struct PanTiltAxisStatus {
  double position_rad = 0.0;     // last read-back of the axis position
  bool link_ok = false;          // the axis' controller is heard from within its supervision time
  std::uint32_t fault_code = 0;  // the last fault code the axis reported, device-specific (0 = none)
};

struct PanTiltCounters {
  std::uint32_t bring_ups = 0;     // completed bring-ups (both axes counted once each)
  std::uint32_t moves_done = 0;    // axis moves that reached their target
  std::uint32_t moves_failed = 0;  // axis moves that failed
  std::uint32_t sdo_timeouts = 0;
  std::uint32_t sdo_aborts = 0;
  std::uint32_t emcy_received = 0;
  std::uint32_t heartbeat_losses = 0;
  std::uint32_t reboots = 0;  // unexpected boot-up messages (a drive restarted)
  std::uint32_t bus_offs = 0;
  std::uint32_t bus_losses = 0;      // the CAN interface went away (unplugged, link down, closed)
  std::uint32_t bus_recoveries = 0;  // the bus came back (after a bus-off or a loss)
  std::uint32_t tx_failures = 0;     // frames the bus refused
};

struct PanTiltStatus {
  PanTiltState state = PanTiltState::kOff;
  Status error = Status::kOk;                  // the last failure (kOk when none since enable())
  char message[kPanTiltMessageCapacity] = {};  // the last failure in words, "" when none
  PanTiltAxisStatus axes[kPanTiltAxes];
  PanTiltCounters counters;
};

class PanTilt {
 public:
  virtual ~PanTilt() = default;

  // Brings the axes up (or back, after a fault, a reboot or a disable) and enables them.
  Status enable() { return do_enable(); }
  // Brings communication up (configuration, read-back) and keeps reading status and position
  // without enabling the power stage (kDisabled when done); enable() later enables.
  Status connect() { return do_connect(); }
  Status disable() { return do_disable(); }
  // Absolute move of both axes. kNonFiniteInput, kOutOfRange outside limits(); the implementation
  // refuses it while not ready (kDeviceUnavailable) or while busy (kInvalidArgument).
  Status move_to(double pan_rad, double tilt_rad) {
    if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad)) return Status::kNonFiniteInput;
    const AxisLimits p = limits(PanTiltAxis::kPan);
    const AxisLimits t = limits(PanTiltAxis::kTilt);
    if (pan_rad < p.min_rad || pan_rad > p.max_rad || tilt_rad < t.min_rad || tilt_rad > t.max_rad) {
      return Status::kOutOfRange;
    }
    return do_move_to(pan_rad, tilt_rad);
  }
  // Moves to the configured home position.
  Status home() { return do_home(); }
  // Handles what came from the devices (waiting at most timeout_ms for the first frame), advances
  // the time-outs and sends what is due. Returns the bus error when the bus fails, else kOk.
  Status service(std::uint32_t timeout_ms) { return do_service(timeout_ms); }

  virtual bool busy() const = 0;  // bring-up, move or disable under way
  virtual AxisLimits limits(PanTiltAxis axis) const = 0;
  virtual const PanTiltStatus& status() const = 0;

 private:
  virtual Status do_enable() = 0;
  virtual Status do_connect() = 0;
  virtual Status do_disable() = 0;
  virtual Status do_move_to(double pan_rad, double tilt_rad) = 0;
  virtual Status do_home() = 0;
  virtual Status do_service(std::uint32_t timeout_ms) = 0;
};

inline const char* pan_tilt_state_name(PanTiltState state) {
  switch (state) {
    case PanTiltState::kOff:
      return "off";
    case PanTiltState::kStarting:
      return "starting";
    case PanTiltState::kReady:
      return "ready";
    case PanTiltState::kMoving:
      return "moving";
    case PanTiltState::kDisabled:
      return "disabled";
    case PanTiltState::kFault:
      return "fault";
    case PanTiltState::kNoResponse:
      return "no response";
    case PanTiltState::kBusOff:
      return "bus-off";
    case PanTiltState::kBusLost:
      return "CAN interface lost";
  }
  return "unknown";
}

}  // namespace hybridloc::hal
