// DriveBringUp: a pure stepper that takes a CiA 402 drive to "operation enabled". Feed it every
// statusword read (by SDO or TPDO) and the time that passed; it answers with the controlword to send
// next, "wait", "done" or "failed". No clock, no bus inside.
//
//   switch on disabled -> 0x06 shutdown -> ready to switch on -> 0x07 switch on -> switched on
//   -> 0x0F enable operation -> operation enabled (done)
//   quick stop active -> 0x00 disable voltage (then as from switch on disabled)
//   fault -> 0x00 then 0x80 (fault reset acts on the rising edge of bit 7); if the drive is still in
//   fault kCia402FaultResetWaitMs after the edge, another edge, kCia402MaxFaultResets edges at most,
//   then failed (kDeviceFault)
//   not ready to switch on, fault reaction active, unknown patterns -> wait (the drive moves by itself)
// Any state other than fault and operation enabled lasting `state_timeout_ms` fails with kTimeout.
// Failure is sticky until reset(). A drive that drops out of operation enabled is stepped back.
#pragma once

#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/cia402.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal::cia402 {

enum class BringUpAction : std::uint8_t {
  kSendControlword,  // send `controlword`, then read the statusword again
  kWait,             // nothing to send now; read the statusword again
  kDone,             // operation enabled (keep sending `controlword` = 0x0F if you send cyclically)
  kFailed,           // see DriveBringUp::status()
};

struct BringUpCommand {
  BringUpAction action = BringUpAction::kWait;
  std::uint16_t controlword = kCwDisableVoltage;
};

class DriveBringUp {
 public:
  explicit DriveBringUp(std::uint32_t state_timeout_ms = kCia402DefaultStateTimeoutMs);

  void reset();
  BringUpCommand on_statusword(std::uint16_t statusword);
  void on_time_passed(std::uint32_t elapsed_ms);

  // kOk when operation enabled, kTimeout or kDeviceFault when failed, kNotConverged while under way.
  Status status() const;
  DriveState state() const { return state_; }                  // as decoded from the last statusword
  std::uint8_t fault_resets() const { return fault_resets_; }  // reset edges sent since reset()

 private:
  enum class FaultPhase : std::uint8_t { kClear, kSet, kWaitAfterSet };
  void fail(Status why);

  std::uint32_t state_timeout_ms_;
  DriveState state_ = DriveState::kUnknown;
  std::uint32_t time_in_state_ms_ = 0;
  FaultPhase fault_phase_ = FaultPhase::kClear;
  std::uint32_t since_reset_edge_ms_ = 0;
  std::uint8_t fault_resets_ = 0;
  Status failure_ = Status::kOk;
  std::uint16_t last_controlword_ = kCwDisableVoltage;
};

}  // namespace hybridloc::hal::cia402
