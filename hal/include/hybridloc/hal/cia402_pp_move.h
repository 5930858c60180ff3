// ProfilePositionMove: the CiA 402 Profile Position set-point handshake as a pure state machine.
//
//   write 0x607A target -> controlword 0x1F (| 0x20 change immediately, | 0x40 relative)
//   -> wait for statusword bit 12 (set-point acknowledge) -> controlword with bit 4 cleared
//   -> wait for bit 12 cleared and bit 10 (target reached) set -> done
//
// The driver does what command() says, reports each completed write with on_written(), and passes
// every statusword and the time that passed. The move fails on fault or fault reaction (kFault), on
// statusword bit 13 (kFollowingError), when the drive leaves "operation enabled" (kNotEnabled), when
// bit 12 does not come within ack_timeout_ms of the set-point write (kAckTimeout), or when the move is
// not done within move_timeout_ms of start() (kMoveTimeout). After a failure command() still carries a
// controlword with bit 4 cleared, so a driver never leaves the set-point bit high.
// The drive is assumed to be in Profile Position mode (0x6061 == 1) and operation enabled.
#pragma once

#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/cia402.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal::cia402 {

struct PpMoveRequest {
  std::int32_t target_position = 0;  // drive position units (object 0x607A)
  bool relative = false;             // controlword bit 6
  bool change_immediately = true;    // controlword bit 5
  std::uint32_t ack_timeout_ms = kCia402DefaultAckTimeoutMs;
  std::uint32_t move_timeout_ms = kCia402DefaultMoveTimeoutMs;
};

enum class PpAction : std::uint8_t {
  kWriteTarget,       // write `target_position` to 0x607A, then on_written()
  kWriteControlword,  // write `controlword` to 0x6040, then on_written()
  kWaitStatusword,    // read the statusword and pass it to on_statusword()
  kDone,
  kFailed,  // failure() says why; send `controlword` (bit 4 cleared) if the drive is enabled
  kIdle,
};

enum class PpFailure : std::uint8_t {
  kNone,
  kAckTimeout,
  kMoveTimeout,
  kFollowingError,
  kFault,
  kNotEnabled
};
const char* pp_failure_name(PpFailure f);

struct PpCommand {
  PpAction action = PpAction::kIdle;
  std::int32_t target_position = 0;
  std::uint16_t controlword = kCwEnableOperation;
};

class ProfilePositionMove {
 public:
  // kInvalidArgument while a move runs or for a zero timeout.
  Status start(const PpMoveRequest& request);
  void cancel();  // back to idle

  PpCommand command() const;
  void on_written();
  void on_statusword(std::uint16_t statusword);
  void on_time_passed(std::uint32_t elapsed_ms);

  bool running() const;
  PpFailure failure() const { return failure_; }
  // kOk done, kTimeout (ack or move timeout), kDeviceFault (fault, following error, not enabled),
  // kNotConverged while running or idle.
  Status status() const;

 private:
  enum class Phase : std::uint8_t {
    kIdle,
    kWriteTarget,
    kSetNewSetPoint,
    kWaitAck,
    kClearSetPoint,
    kWaitTargetReached,
    kDone,
    kFailed,
  };
  void fail(PpFailure why);
  std::uint16_t base_controlword() const;

  PpMoveRequest request_;
  Phase phase_ = Phase::kIdle;
  PpFailure failure_ = PpFailure::kNone;
  std::uint32_t elapsed_ms_ = 0;   // since start()
  std::uint32_t ack_wait_ms_ = 0;  // since the set-point write completed
};

}  // namespace hybridloc::hal::cia402
