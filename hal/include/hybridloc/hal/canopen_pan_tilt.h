// CanopenPanTilt: PanTilt over two CiA 402 drives in Profile Position mode on a CanBus (CANopen
// master: NMT, expedited SDO, heartbeat consumer, EMCY). No heap: place it in static storage.
//
// Bring-up per axis: NMT reset communication -> boot-up (within boot_timeout_ms) -> SDO: 0x6060 := 1,
// read back 0x6061 (must be 1), 0x6081/0x6083/0x6084 profile, 0x1017 heartbeat -> NMT start ->
// DriveBringUp (controlword 0x06/0x07/0x0F with statusword read-back, fault reset edges).
// Moves: ProfilePositionMove handshake over SDO; statusword and 0x6064 are read while moving and
// every status_poll_ms while standing. Home = a move to the configured home angles (absolute
// encoders: no homing method is run).
// Supervision: no heartbeat within heartbeat_timeout_ms -> kNoResponse; a heartbeat again ->
// configured and enabled again. A boot-up while running (a drive reboot) -> brought up again
// (auto_recover). SDO timeout -> kNoResponse until enable() or a boot-up; SDO abort -> kFault with
// the decoded text; EMCY -> recorded (code and name in the message); drive fault -> kFault until
// enable() (fault reset). Bus-off -> kBusOff; interface gone (unplugged, link down, socket closed)
// -> kBusLost. Either way nothing is sent, recover() is called every bus_recover_delay_ms until the
// bus reports itself active again (for bus-off: after the controller's restart, see
// socketcan_bus.h), then a full bring-up if the axes had been connected or enabled. When recover()
// fails (an adopted socket that is gone, a missing interface) busy() is false and the message says
// why; retries go on.
// connect(): bring-up without Enable Operation (kDisabled), for reading status.
#pragma once

#include <cstdint>

#include "hybridloc/hal/can_bus.h"
#include "hybridloc/hal/canopen_sdo_client.h"
#include "hybridloc/hal/cia402.h"
#include "hybridloc/hal/cia402_bringup.h"
#include "hybridloc/hal/cia402_pp_move.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/pan_tilt.h"

namespace hybridloc::hal {

struct CanopenAxisConfig {
  std::uint8_t node = 5;
  double counts_per_rad = 10000.0;  // drive position units per radian (negative flips the axis)
  AxisLimits limits;
  double home_rad = 0.0;
};

struct CanopenPanTiltConfig {
  // Pan = node 5, +-170 deg; tilt = node 6, -30..+60 deg.
  CanopenAxisConfig axes[kPanTiltAxes] = {
      {5, 10000.0, {-2.9670597283903604, 2.9670597283903604}, 0.0},
      {6, 10000.0, {-0.5235987755982988, 1.0471975511965976}, 0.0},
  };
  std::uint32_t profile_velocity = 20000;       // counts/s (0x6081)
  std::uint32_t profile_acceleration = 100000;  // counts/s^2 (0x6083)
  std::uint32_t profile_deceleration = 100000;  // counts/s^2 (0x6084)
  std::uint16_t heartbeat_ms = 100;             // drive's producer time (0x1017)
  std::uint32_t heartbeat_timeout_ms = 350;     // consumer: loss after this without a heartbeat
  std::uint32_t boot_timeout_ms = 1000;         // reset communication -> boot-up
  std::uint32_t sdo_timeout_ms = kSdoDefaultTimeoutMs;
  std::uint8_t sdo_retries = kSdoDefaultRetries;
  std::uint32_t status_poll_ms = 50;  // statusword + position read while standing
  std::uint32_t move_timeout_ms = kCia402DefaultMoveTimeoutMs;
  std::uint32_t bus_recover_delay_ms = 100;
  std::uint32_t send_timeout_ms = 5;
  bool auto_recover = true;  // bring a rebooted drive or a returning heartbeat up again
};

// The CANopen / CiA 402 detail of one axis, beside the generic PanTiltAxisStatus.
struct CanopenAxisStatus {
  std::uint8_t node = 0;
  std::int32_t position_counts = 0;  // last read-back (0x6064) in drive counts
  std::uint16_t statusword = 0;      // last read (0x6041)
  cia402::DriveState drive_state = cia402::DriveState::kUnknown;
  bool heartbeat_ok = false;          // heartbeats arrive within the supervision time
  std::uint16_t last_emcy_code = 0;   // last EMCY error code (0 = reset / none)
  std::uint32_t last_abort_code = 0;  // last SDO abort code from this node
};

class CanopenPanTilt final : public PanTilt {
 public:
  // kInvalidArgument from every call when the configuration is bad (see config_status()).
  CanopenPanTilt(CanBus& bus, const Clock& clock,
                 const CanopenPanTiltConfig& config = CanopenPanTiltConfig());

  Status config_status() const { return config_status_; }
  bool busy() const override;
  AxisLimits limits(PanTiltAxis axis) const override;
  const PanTiltStatus& status() const override { return status_; }
  const CanopenAxisStatus& canopen_axis(PanTiltAxis axis) const {
    return detail_[static_cast<std::size_t>(axis)];
  }

 private:
  enum class Phase : std::uint8_t {
    kOff,
    kWaitBoot,
    kConfigure,
    kEnable,
    kReady,
    kMoving,
    kDisabling,
    kDisabled,
    kFault,
    kNoResponse,
  };
  enum class Op : std::uint8_t { kNone, kConfig, kReadStatus, kReadPosition, kWriteControlword, kPpWrite };

  struct Axis {
    Axis() : sdo(1) {}
    CanopenAxisConfig config;
    Phase phase = Phase::kOff;
    canopen::SdoClient sdo;
    cia402::DriveBringUp bringup;
    cia402::ProfilePositionMove pp;
    Op op = Op::kNone;
    std::uint8_t config_step = 0;
    std::uint64_t phase_since_us = 0;
    std::uint64_t next_poll_us = 0;
    std::uint64_t last_heartbeat_us = 0;
    bool heartbeat_lost = false;
    bool configured = false;  // the SDO configuration completed since the last reset
    bool read_position_next = false;
    bool pp_cleanup_sent = false;
  };

  Status do_enable() override;
  Status do_connect() override;
  Status do_disable() override;
  Status do_move_to(double pan_rad, double tilt_rad) override;
  Status do_home() override;
  Status do_service(std::uint32_t timeout_ms) override;

  void handle_frame(const CanFrame& frame);
  void step_axis(std::size_t i);
  void on_sdo_result(std::size_t i);
  void start_next_transfer(std::size_t i);
  void start_full_bring_up(std::size_t i);
  void set_phase(std::size_t i, Phase phase);
  void axis_failed(std::size_t i, Phase phase, Status error, const char* fmt, ...)
      __attribute__((format(printf, 5, 6)));
  void send(const CanFrame& frame);
  void sdo_started(std::size_t i, Status started);
  void pump(std::size_t i);
  void update_state();
  void check_bus();
  void enter_bus_down(bool lost);
  void service_bus_down();

  CanBus& bus_;
  const Clock& clock_;
  CanopenPanTiltConfig config_;
  Status config_status_ = Status::kOk;
  Axis axes_[kPanTiltAxes];
  PanTiltStatus status_;
  CanopenAxisStatus detail_[kPanTiltAxes];
  std::uint64_t now_us_ = 0;
  std::uint64_t last_time_us_ = 0;
  bool time_started_ = false;
  bool want_enabled_ = false;
  bool want_connected_ = false;  // connect() or enable(): keep communication up
  bool bus_off_ = false;         // the bus is down (bus-off or lost): nothing is sent
  bool bus_lost_ = false;        // down because the interface went away (else bus-off)
  bool bus_recovering_ = true;   // the last recover() was accepted (false: it cannot be done now)
  std::uint64_t recover_at_us_ = 0;
};

}  // namespace hybridloc::hal
