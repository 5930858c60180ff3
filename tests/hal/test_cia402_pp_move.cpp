#include "hybridloc/hal/cia402_pp_move.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal::cia402;

namespace {

constexpr std::uint16_t kEnabled = 0x0237;        // operation enabled, target not reached
constexpr std::uint16_t kEnabledAck = 0x1237;     // + set-point acknowledge
constexpr std::uint16_t kAckAndReached = 0x1637;  // + target reached, ack still high
constexpr std::uint16_t kReached = 0x0637;        // target reached, ack cleared

// Runs the move up to the wait for the acknowledge.
void to_wait_for_ack(ProfilePositionMove& m, const PpMoveRequest& req) {
  CHECK(m.start(req) == Status::kOk);
  CHECK(m.command().action == PpAction::kWriteTarget);
  m.on_written();
  CHECK(m.command().action == PpAction::kWriteControlword);
  m.on_written();
  CHECK(m.command().action == PpAction::kWaitStatusword);
}

}  // namespace

TEST_GROUP(Cia402PpMove){};

TEST(Cia402PpMove, HandshakeInOrder) {
  ProfilePositionMove m;
  PpMoveRequest req;
  req.target_position = -10000;
  CHECK(m.start(req) == Status::kOk);
  PpCommand c = m.command();
  CHECK(c.action == PpAction::kWriteTarget);
  LONGS_EQUAL(-10000, c.target_position);
  m.on_written();
  c = m.command();
  CHECK(c.action == PpAction::kWriteControlword);
  LONGS_EQUAL(0x3F, c.controlword);  // enable operation + new set-point + change immediately
  m.on_written();
  CHECK(m.command().action == PpAction::kWaitStatusword);
  m.on_statusword(kEnabled);
  CHECK(m.command().action == PpAction::kWaitStatusword);
  m.on_statusword(kEnabledAck);
  c = m.command();
  CHECK(c.action == PpAction::kWriteControlword);
  LONGS_EQUAL(0x2F, c.controlword);  // bit 4 cleared
  m.on_written();
  m.on_statusword(kAckAndReached);  // the drive has not dropped the ack yet
  CHECK(m.command().action == PpAction::kWaitStatusword);
  m.on_statusword(kEnabled);  // moving
  CHECK(m.running());
  m.on_statusword(kReached);
  CHECK(m.command().action == PpAction::kDone);
  CHECK(m.status() == Status::kOk);
  CHECK_FALSE(m.running());
}

TEST(Cia402PpMove, RelativeWithoutChangeImmediately) {
  ProfilePositionMove m;
  PpMoveRequest req;
  req.relative = true;
  req.change_immediately = false;
  CHECK(m.start(req) == Status::kOk);
  m.on_written();
  LONGS_EQUAL(0x5F, m.command().controlword);
  m.on_written();
  m.on_statusword(kEnabledAck);
  LONGS_EQUAL(0x4F, m.command().controlword);
}

TEST(Cia402PpMove, StaleTargetReachedBeforeTheAckDoesNotFinish) {
  ProfilePositionMove m;
  to_wait_for_ack(m, PpMoveRequest());
  m.on_statusword(kReached);  // still reached from the previous move
  CHECK(m.command().action == PpAction::kWaitStatusword);
  CHECK(m.running());
}

TEST(Cia402PpMove, NoAcknowledgeTimesOutWithBit4Cleared) {
  ProfilePositionMove m;
  PpMoveRequest req;
  req.ack_timeout_ms = 200;
  to_wait_for_ack(m, req);
  m.on_time_passed(199);
  CHECK(m.running());
  m.on_time_passed(1);
  const PpCommand c = m.command();
  CHECK(c.action == PpAction::kFailed);
  CHECK(m.failure() == PpFailure::kAckTimeout);
  CHECK(m.status() == Status::kTimeout);
  LONGS_EQUAL(0, c.controlword & kCwNewSetPoint);
}

TEST(Cia402PpMove, TimeBeforeTheSetPointWriteIsNotAckTime) {
  ProfilePositionMove m;
  PpMoveRequest req;
  req.ack_timeout_ms = 200;
  CHECK(m.start(req) == Status::kOk);
  m.on_time_passed(150);  // the target write takes a while
  m.on_written();
  m.on_written();
  m.on_time_passed(150);
  CHECK(m.running());
}

TEST(Cia402PpMove, TargetNeverReachedTimesOut) {
  ProfilePositionMove m;
  PpMoveRequest req;
  req.move_timeout_ms = 1000;
  to_wait_for_ack(m, req);
  m.on_statusword(kEnabledAck);
  m.on_written();
  for (int i = 0; i < 99; ++i) {
    m.on_statusword(kEnabled);
    m.on_time_passed(10);
  }
  CHECK(m.running());
  m.on_time_passed(10);
  CHECK(m.failure() == PpFailure::kMoveTimeout);
  CHECK(m.status() == Status::kTimeout);
}

TEST(Cia402PpMove, FaultDuringTheMoveFails) {
  ProfilePositionMove m;
  to_wait_for_ack(m, PpMoveRequest());
  m.on_statusword(kEnabledAck);
  m.on_written();
  m.on_statusword(0x0218);
  CHECK(m.failure() == PpFailure::kFault);
  CHECK(m.status() == Status::kDeviceFault);
  CHECK(m.command().action == PpAction::kFailed);
}

TEST(Cia402PpMove, FollowingErrorFails) {
  ProfilePositionMove m;
  to_wait_for_ack(m, PpMoveRequest());
  m.on_statusword(kEnabledAck);
  m.on_written();
  m.on_statusword(kEnabled | kSwFollowingError);
  CHECK(m.failure() == PpFailure::kFollowingError);
  STRCMP_EQUAL("following error (statusword bit 13)", pp_failure_name(m.failure()));
}

TEST(Cia402PpMove, LeavingOperationEnabledFails) {
  ProfilePositionMove m;
  to_wait_for_ack(m, PpMoveRequest());
  m.on_statusword(0x0233);  // switched on: the drive was disabled under us
  CHECK(m.failure() == PpFailure::kNotEnabled);
  ProfilePositionMove q;
  to_wait_for_ack(q, PpMoveRequest());
  q.on_statusword(0x0217);  // quick stop
  CHECK(q.failure() == PpFailure::kNotEnabled);
}

TEST(Cia402PpMove, StartWhileRunningIsRefusedAndAgainAfterDone) {
  ProfilePositionMove m;
  CHECK(m.start(PpMoveRequest()) == Status::kOk);
  CHECK(m.start(PpMoveRequest()) == Status::kInvalidArgument);
  m.cancel();
  CHECK(m.command().action == PpAction::kIdle);
  PpMoveRequest zero;
  zero.ack_timeout_ms = 0;
  CHECK(m.start(zero) == Status::kInvalidArgument);
  to_wait_for_ack(m, PpMoveRequest());
  m.on_statusword(kEnabledAck);
  m.on_written();
  m.on_statusword(kReached);
  CHECK(m.status() == Status::kOk);
  CHECK(m.start(PpMoveRequest()) == Status::kOk);
  CHECK(m.status() == Status::kNotConverged);
}
