#include "hybridloc/hal/cia402_bringup.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal::cia402;

namespace {

// A minimal CiA 402 device-control model: enough transitions to check the stepper against.
struct ModelDrive {
  DriveState state = DriveState::kSwitchOnDisabled;
  bool fault_persists = false;
  bool bit7 = false;
  bool ignores_shutdown = false;

  std::uint16_t statusword() const {
    switch (state) {
      case DriveState::kNotReadyToSwitchOn:
        return 0x0200;
      case DriveState::kSwitchOnDisabled:
        return 0x0250;
      case DriveState::kReadyToSwitchOn:
        return 0x0231;
      case DriveState::kSwitchedOn:
        return 0x0233;
      case DriveState::kOperationEnabled:
        return 0x0237;
      case DriveState::kQuickStopActive:
        return 0x0217;
      case DriveState::kFaultReactionActive:
        return 0x021F;
      case DriveState::kFault:
        return 0x0218;
      case DriveState::kUnknown:
        break;
    }
    return 0x0001;
  }

  void apply(std::uint16_t cw) {
    const bool rising7 = (cw & 0x80) != 0 && !bit7;
    bit7 = (cw & 0x80) != 0;
    if (state == DriveState::kFault) {
      if (rising7 && !fault_persists) state = DriveState::kSwitchOnDisabled;
      return;
    }
    if ((cw & 0x02) == 0) {  // disable voltage
      state = DriveState::kSwitchOnDisabled;
      return;
    }
    const std::uint16_t cmd = cw & 0x8F;
    if (state == DriveState::kSwitchOnDisabled && cmd == 0x06 && !ignores_shutdown) {
      state = DriveState::kReadyToSwitchOn;
    } else if (state == DriveState::kReadyToSwitchOn && cmd == 0x07) {
      state = DriveState::kSwitchedOn;
    } else if (state == DriveState::kSwitchedOn && cmd == 0x0F) {
      state = DriveState::kOperationEnabled;
    }
  }
};

// Runs the stepper against the model, 10 ms per cycle; records the controlwords sent.
struct Run {
  std::uint16_t sent[32] = {};
  int count = 0;
  BringUpAction last = BringUpAction::kWait;
};

Run step_until_settled(DriveBringUp& b, ModelDrive& d, int max_cycles = 200) {
  Run r;
  for (int i = 0; i < max_cycles; ++i) {
    const BringUpCommand c = b.on_statusword(d.statusword());
    r.last = c.action;
    if (c.action == BringUpAction::kDone || c.action == BringUpAction::kFailed) break;
    if (c.action == BringUpAction::kSendControlword) {
      if (r.count < 32) r.sent[r.count++] = c.controlword;
      d.apply(c.controlword);
    }
    b.on_time_passed(10);
  }
  return r;
}

void check_sequence(const Run& r, const std::uint16_t* expected, int n) {
  LONGS_EQUAL(n, r.count);
  for (int i = 0; i < n && i < r.count; ++i) LONGS_EQUAL(expected[i], r.sent[i]);
}

}  // namespace

TEST_GROUP(Cia402BringUp){};

TEST(Cia402BringUp, FromSwitchOnDisabled) {
  DriveBringUp b;
  ModelDrive d;
  const Run r = step_until_settled(b, d);
  const std::uint16_t expected[] = {0x06, 0x07, 0x0F};
  check_sequence(r, expected, 3);
  CHECK(r.last == BringUpAction::kDone);
  CHECK(b.status() == Status::kOk);
}

TEST(Cia402BringUp, FromReadyToSwitchOn) {
  DriveBringUp b;
  ModelDrive d;
  d.state = DriveState::kReadyToSwitchOn;
  const std::uint16_t expected[] = {0x07, 0x0F};
  check_sequence(step_until_settled(b, d), expected, 2);
  CHECK(b.status() == Status::kOk);
}

TEST(Cia402BringUp, FromSwitchedOn) {
  DriveBringUp b;
  ModelDrive d;
  d.state = DriveState::kSwitchedOn;
  const std::uint16_t expected[] = {0x0F};
  check_sequence(step_until_settled(b, d), expected, 1);
}

TEST(Cia402BringUp, OperationEnabledIsDoneAtOnce) {
  DriveBringUp b;
  const BringUpCommand c = b.on_statusword(0x0637);
  CHECK(c.action == BringUpAction::kDone);
  LONGS_EQUAL(0x0F, c.controlword);
  CHECK(b.status() == Status::kOk);
}

TEST(Cia402BringUp, FromQuickStopActive) {
  DriveBringUp b;
  ModelDrive d;
  d.state = DriveState::kQuickStopActive;
  const std::uint16_t expected[] = {0x00, 0x06, 0x07, 0x0F};
  check_sequence(step_until_settled(b, d), expected, 4);
  CHECK(b.status() == Status::kOk);
}

TEST(Cia402BringUp, FaultIsResetByARisingEdge) {
  DriveBringUp b;
  ModelDrive d;
  d.state = DriveState::kFault;
  d.bit7 = true;  // the master left bit 7 set before: 0x80 alone would be no edge
  const Run r = step_until_settled(b, d);
  const std::uint16_t expected[] = {0x00, 0x80, 0x06, 0x07, 0x0F};
  check_sequence(r, expected, 5);
  CHECK(b.status() == Status::kOk);
  LONGS_EQUAL(1, b.fault_resets());
}

TEST(Cia402BringUp, PersistentFaultGivesUpAfterThreeEdges) {
  DriveBringUp b;
  ModelDrive d;
  d.state = DriveState::kFault;
  d.fault_persists = true;
  const Run r = step_until_settled(b, d);
  const std::uint16_t expected[] = {0x00, 0x80, 0x00, 0x80, 0x00, 0x80, 0x00};
  check_sequence(r, expected, 7);
  CHECK(r.last == BringUpAction::kFailed);
  CHECK(b.status() == Status::kDeviceFault);
  LONGS_EQUAL(3, b.fault_resets());
}

TEST(Cia402BringUp, WaitsInFaultBetweenEdges) {
  DriveBringUp b;
  CHECK(b.on_statusword(0x0218).controlword == 0x00);
  CHECK(b.on_statusword(0x0218).controlword == 0x80);
  const BringUpCommand w = b.on_statusword(0x0218);
  CHECK(w.action == BringUpAction::kWait);
  b.on_time_passed(199);
  CHECK(b.on_statusword(0x0218).action == BringUpAction::kWait);
  b.on_time_passed(1);
  const BringUpCommand again = b.on_statusword(0x0218);
  CHECK(again.action == BringUpAction::kSendControlword);
  LONGS_EQUAL(0x00, again.controlword);
}

TEST(Cia402BringUp, FaultReactionAndNotReadyAreWaitedOut) {
  DriveBringUp b;
  CHECK(b.on_statusword(0x021F).action == BringUpAction::kWait);
  CHECK(b.on_statusword(0x0200).action == BringUpAction::kWait);
  CHECK(b.on_statusword(0x0250).controlword == 0x06);
}

TEST(Cia402BringUp, DriveStuckInAStateTimesOut) {
  DriveBringUp b(500);
  ModelDrive d;
  d.ignores_shutdown = true;
  const Run r = step_until_settled(b, d);
  CHECK(r.last == BringUpAction::kFailed);
  CHECK(b.status() == Status::kTimeout);
  CHECK(b.state() == DriveState::kSwitchOnDisabled);
}

TEST(Cia402BringUp, FailureIsStickyUntilReset) {
  DriveBringUp b(100);
  b.on_statusword(0x0200);
  b.on_time_passed(100);
  CHECK(b.status() == Status::kTimeout);
  CHECK(b.on_statusword(0x0250).action == BringUpAction::kFailed);
  b.reset();
  CHECK(b.status() == Status::kNotConverged);
  CHECK(b.on_statusword(0x0250).controlword == 0x06);
}

TEST(Cia402BringUp, DriveDroppingOutIsSteppedBack) {
  DriveBringUp b;
  CHECK(b.on_statusword(0x0237).action == BringUpAction::kDone);
  const BringUpCommand c = b.on_statusword(0x0233);
  CHECK(c.action == BringUpAction::kSendControlword);
  LONGS_EQUAL(0x0F, c.controlword);
  CHECK(b.status() == Status::kNotConverged);
}
