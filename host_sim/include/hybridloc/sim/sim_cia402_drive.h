// Simulated CiA 402 servo drives at the wire: SimCia402Drive is one drive (NMT slave with boot-up
// and heartbeat producer 0x1017, expedited SDO server, CiA 402 device-control state machine,
// Profile Position motion with velocity and acceleration limits, EMCY on faults, injectable faults);
// SimCanBus serves several drives on one end of an AF_UNIX SOCK_SEQPACKET socketpair that carries
// 16-byte `struct can_frame` records, so the real SocketCanBus runs unchanged on the other end.
//
// Time: the simulation owns it. Nothing runs by itself: SimCanBus::step(now_us) reads every pending
// record, answers it at once (SDO answers, NMT effects), then advances motion and heartbeats to
// now_us and writes what the drives produced. A test alternates driver.service(0) and
// sim.step(clock.now_us()) in one thread with a ManualClock: deterministic, faster than real time.
//
// Frames use the hal codecs (canopen.h, canopen_sdo.h, can_frame.h) from the device side.
// The default pan/tilt wiring is node 5 = pan, node 6 = tilt (docs/pan-tilt.md).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hybridloc/hal/can_frame.h"
#include "hybridloc/hal/canopen.h"
#include "hybridloc/hal/cia402.h"

namespace hybridloc::sim {

struct SimCia402Config {
  std::uint8_t node = 5;
  double initial_position = 0.0;                // counts (0x6064) at power-on; kept over a reboot
  std::uint32_t default_velocity = 20000;       // counts/s, 0x6081 after a reset
  std::uint32_t default_acceleration = 100000;  // counts/s^2, 0x6083 / 0x6084 after a reset
  std::uint32_t boot_time_us = 5000;            // reset (NMT or reboot) -> boot-up message
};

struct SimCia402Counters {
  std::uint32_t frames_in = 0;  // frames addressed to this drive (NMT included)
  std::uint32_t sdo_requests = 0;
  std::uint32_t sdo_aborts_sent = 0;
  std::uint32_t sdo_ignored = 0;  // undecodable, silent, or NMT stopped
  std::uint32_t emcy_sent = 0;
  std::uint32_t heartbeats_sent = 0;
  std::uint32_t boot_ups_sent = 0;
  std::uint32_t set_points = 0;  // accepted new set-points
};

class SimCia402Drive {
 public:
  explicit SimCia402Drive(const SimCia402Config& config);

  // Power on: boot-up after boot_time_us, then pre-operational.
  void power_on(std::uint64_t now_us);
  void on_frame(const hal::CanFrame& frame, std::uint64_t now_us);
  void step(std::uint64_t now_us);
  // Frames produced so far, oldest first; false when none.
  bool take_frame(hal::CanFrame& out);

  // ---- Injectable faults.
  // Following error: statusword bit 13, fault reaction then fault, EMCY 0x8611.
  void inject_following_error(std::uint64_t now_us);
  // Any other fault with its EMCY code (e.g. 0x4310 over-temperature).
  void inject_fault(std::uint16_t emcy_code, std::uint64_t now_us);
  // Loses every volatile state (objects, CiA 402 state, NMT) and boots again; the position stays.
  void reboot(std::uint64_t now_us);
  void set_sdo_silent(bool silent) { sdo_silent_ = silent; }  // no SDO answers (client times out)
  // Every SDO access to `index` is answered with abort `code` (0 = normal again).
  void set_abort_object(std::uint16_t index, std::uint32_t code) {
    abort_index_ = index;
    abort_code_ = code;
  }
  void set_heartbeat_paused(bool paused) { heartbeat_paused_ = paused; }
  // 0x6060 writes are acknowledged but 0x6061 never changes (a silent mode-change failure).
  void set_ignore_mode_change(bool ignore) { ignore_mode_change_ = ignore; }

  // ---- Observation.
  std::uint8_t node() const { return config_.node; }
  double position() const { return position_; }  // counts
  double velocity() const { return velocity_; }  // counts/s
  std::int32_t target() const { return target_; }
  hal::cia402::DriveState drive_state() const { return state_; }
  hal::canopen::NmtState nmt_state() const { return nmt_; }
  std::uint16_t statusword() const;
  std::uint16_t controlword() const { return controlword_; }
  std::int8_t mode_display() const { return mode_display_; }
  std::uint16_t heartbeat_ms() const { return heartbeat_ms_; }
  const SimCia402Counters& counters() const { return counters_; }

 private:
  void reset_application();
  void reset_communication(std::uint64_t now_us);
  void on_nmt(hal::canopen::NmtCommand command, std::uint64_t now_us);
  void on_sdo(const hal::CanFrame& frame);
  void on_controlword(std::uint16_t cw);
  void enter_fault(std::uint16_t emcy_code, std::uint8_t error_register);
  void integrate(double dt_s);
  void push(const Result<hal::CanFrame>& frame);
  void sdo_abort(std::uint16_t index, std::uint8_t subindex, std::uint32_t code);

  SimCia402Config config_;
  // Produced frames: a fixed ring, so a stepped drive allocates nothing (HeapGuard in the tests).
  static constexpr std::size_t kOutCapacity = 64;
  hal::CanFrame out_[kOutCapacity];
  std::size_t out_head_ = 0;
  std::size_t out_count_ = 0;
  std::uint32_t out_overflows_ = 0;
  SimCia402Counters counters_;
  // NMT
  hal::canopen::NmtState nmt_ = hal::canopen::NmtState::kBootUp;
  bool booting_ = false;
  std::uint64_t boot_due_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  std::uint64_t last_step_us_ = 0;
  bool stepped_ = false;
  // Objects
  std::uint16_t heartbeat_ms_ = 0;
  std::uint16_t controlword_ = 0;
  std::int8_t mode_ = 0;
  std::int8_t mode_display_ = 0;
  std::int32_t target_written_ = 0;  // 0x607A
  std::uint32_t velocity_limit_ = 0;
  std::uint32_t acceleration_ = 0;
  std::uint32_t deceleration_ = 0;
  std::uint8_t error_register_ = 0;
  // CiA 402 and motion
  hal::cia402::DriveState state_ = hal::cia402::DriveState::kNotReadyToSwitchOn;
  bool fault_reaction_pending_ = false;
  bool following_error_ = false;
  bool set_point_ack_ = false;
  bool moving_ = false;
  std::int32_t target_ = 0;
  double position_ = 0.0;
  double velocity_ = 0.0;
  // Injected faults
  bool sdo_silent_ = false;
  std::uint16_t abort_index_ = 0;
  std::uint32_t abort_code_ = 0;
  bool heartbeat_paused_ = false;
  bool ignore_mode_change_ = false;
};

struct SimCanBusCounters {
  std::uint32_t records_in = 0;
  std::uint32_t records_out = 0;
  std::uint32_t bad_records = 0;     // not 16 bytes or not decodable
  std::uint32_t write_failures = 0;  // the master's queue was full or gone
};

class SimCanBus {
 public:
  // `fd`: the simulator's end of the socketpair (owned, closed by the destructor).
  explicit SimCanBus(int fd);
  ~SimCanBus();
  SimCanBus(const SimCanBus&) = delete;
  SimCanBus& operator=(const SimCanBus&) = delete;

  SimCia402Drive& add_drive(const SimCia402Config& config);
  SimCia402Drive* drive(std::uint8_t node);  // nullptr when there is none
  void power_on(std::uint64_t now_us);
  // Reads and answers every pending record, advances every drive to now_us, writes their frames.
  void step(std::uint64_t now_us);
  // Writes a SocketCAN error frame with these class bits (0x40 bus-off, 0x100 restarted, 0x04
  // controller with `controller` status in data[1]) as the kernel would deliver it.
  void inject_error_frame(std::uint32_t class_bits, std::uint8_t controller = 0);
  // While set, frames from the master are read and dropped (a cut cable).
  void set_disconnected(bool cut) { disconnected_ = cut; }
  // The master's controller goes bus-off: a bus-off error frame (0x40) now; until now_us +
  // restart_after_us nothing passes either way (frames from the master are read, counted in
  // records_in, and dropped; the drives' frames are dropped), then a "restarted" error frame
  // (0x100), as the kernel sends with restart-ms, and traffic flows again.
  void inject_bus_off(std::uint64_t now_us, std::uint64_t restart_after_us);
  bool bus_off() const { return bus_off_; }
  // Closes the simulator's end of the socketpair (the adapter unplugged): the master sees its peer go.
  void cut_cable();
  const SimCanBusCounters& counters() const { return counters_; }

 private:
  void write_frame(const hal::CanFrame& frame);

  int fd_;
  bool disconnected_ = false;
  bool bus_off_ = false;
  std::uint64_t restart_at_us_ = 0;
  std::vector<std::unique_ptr<SimCia402Drive>> drives_;
  SimCanBusCounters counters_;
};

// socketpair(AF_UNIX, SOCK_SEQPACKET): fds[0] for the master (SocketCanBus::adopt), fds[1] for the
// simulator (SimCanBus). False (errno set) on failure.
bool make_can_socketpair(int fds[2]);

}  // namespace hybridloc::sim
