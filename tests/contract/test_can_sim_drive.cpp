// The simulated CiA 402 drive, driven by hand through the real SocketCanBus over the socketpair:
// boot-up, the SDO vectors of protocols.md, aborts, the device-control state machine and the
// Profile Position trapezoid.
#include <cmath>
#include <cstring>

#include "hybridloc/hal/candump.h"
#include "hybridloc/hal/canopen.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/sim/sim_cia402_drive.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::sim;

namespace {

using test::frame;

const char* text(const CanFrame& f) {
  static char buf[kCandumpLineCapacity];
  if (!format_can_frame_text(f, buf).ok()) return "<invalid>";
  return buf;
}

struct Rig {
  std::uint64_t now_us = 0;
  SocketCanBus bus;
  SimCanBus* sim = nullptr;
  int fds[2] = {-1, -1};
  Rig() {
    CHECK(make_can_socketpair(fds));
    CHECK(bus.adopt(fds[0]) == Status::kOk);
    sim = new SimCanBus(fds[1]);
    sim->add_drive(SimCia402Config{});
    sim->power_on(0);
  }
  ~Rig() { delete sim; }
  SimCia402Drive& drive() { return *sim->drive(5); }
  void advance_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) {
      now_us += 1000;
      sim->step(now_us);
    }
  }
  // Sends `request`, steps the sim once and returns the answer ("<none>" when none came).
  const char* ask(const char* request) {
    CHECK(bus.send(frame(request), 10) == Status::kOk);
    advance_ms(1);
    CanFrame got;
    if (bus.receive(&got, 20) != Status::kOk) return "<none>";
    return text(got);
  }
};

}  // namespace

TEST_GROUP(SimCia402Drive){};

TEST(SimCia402Drive, SendsBootUpThenAnswersTheProtocolVectors) {
  Rig rig;
  rig.advance_ms(10);
  CanFrame got;
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  STRCMP_EQUAL("705#00", text(got));
  STRCMP_EQUAL("585#6060600000000000", rig.ask("605#2F60600001000000"));
  STRCMP_EQUAL("585#4F61600001000000", rig.ask("605#4061600000000000"));
  STRCMP_EQUAL("585#8099600000000206", rig.ask("605#4099600000000000"));
  STRCMP_EQUAL("585#8064600002000106", rig.ask("605#2364600001000000"));  // read-only
  STRCMP_EQUAL("585#8081600010000706", rig.ask("605#2B81600001000000"));  // length mismatch
}

TEST(SimCia402Drive, ControlwordSequenceEnablesAndTheStatuswordMatchesTheVector) {
  Rig rig;
  rig.advance_ms(10);
  CanFrame got;
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  STRCMP_EQUAL("585#4B41600040060000", rig.ask("605#4041600000000000"));  // switch on disabled
  rig.ask("605#2B40600006000000");
  rig.ask("605#2B40600007000000");
  rig.ask("605#2B40600006000000");
  rig.ask("605#2B40600007000000");
  rig.ask("605#2B4060000F000000");
  CHECK(rig.drive().drive_state() == cia402::DriveState::kOperationEnabled);
  STRCMP_EQUAL("585#4B41600037060000", rig.ask("605#4041600000000000"));
}

TEST(SimCia402Drive, ProfilePositionMoveFollowsTheTrapezoid) {
  Rig rig;
  rig.advance_ms(10);
  CanFrame got;
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  rig.ask("605#2F60600001000000");
  rig.ask("605#2B40600006000000");
  rig.ask("605#2B40600007000000");
  rig.ask("605#2B4060000F000000");
  rig.ask("605#237A6000F0D8FFFF");  // target -10000
  rig.ask("605#2B4060003F000000");  // new set-point, change immediately
  CHECK((rig.drive().statusword() & cia402::kSwSetPointAck) != 0);
  rig.ask("605#2B4060002F000000");
  // v = 20000 counts/s, a = 100000 counts/s^2: two 0.2 s ramps of 2000 counts, 6000 counts at
  // full speed in 0.3 s -> 0.7 s in all.
  rig.advance_ms(300);
  CHECK((rig.drive().statusword() & cia402::kSwTargetReached) == 0);
  DOUBLES_EQUAL(20000.0, std::fabs(rig.drive().velocity()), 1.0);
  rig.advance_ms(350);
  CHECK((rig.drive().statusword() & cia402::kSwTargetReached) == 0);
  rig.advance_ms(70);
  CHECK((rig.drive().statusword() & cia402::kSwTargetReached) != 0);
  DOUBLES_EQUAL(-10000.0, rig.drive().position(), 0.5);
  STRCMP_EQUAL("585#43646000F0D8FFFF", rig.ask("605#4064600000000000"));
}

TEST(SimCia402Drive, HeartbeatFollowsTheConfiguredPeriodAndCanBePaused) {
  Rig rig;
  rig.advance_ms(10);
  CanFrame got;
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  STRCMP_EQUAL("585#6017100000000000", rig.ask("605#2B17100064000000"));  // 100 ms
  rig.ask("000#0105");
  rig.advance_ms(1000);
  int beats = 0;
  while (rig.bus.receive(&got, 0) == Status::kOk) {
    if (got.id == 0x705) {
      STRCMP_EQUAL("705#05", text(got));
      ++beats;
    }
  }
  CHECK(beats >= 9 && beats <= 11);
  rig.drive().set_heartbeat_paused(true);
  rig.advance_ms(500);
  CHECK(rig.bus.receive(&got, 0) == Status::kTimeout);
}

TEST(SimCia402Drive, FollowingErrorFaultsWithEmcyAndResetsOnTheEdge) {
  Rig rig;
  rig.advance_ms(10);
  CanFrame got;
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  rig.drive().inject_following_error(rig.now_us);
  rig.advance_ms(2);
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  STRCMP_EQUAL("085#1186210000000000", text(got));
  CHECK(rig.drive().drive_state() == cia402::DriveState::kFault);
  rig.ask("605#2B40600000000000");
  STRCMP_EQUAL("585#6040600000000000", rig.ask("605#2B40600080000000"));
  CHECK(rig.bus.receive(&got, 20) == Status::kOk);
  STRCMP_EQUAL("085#0000000000000000", text(got));
  CHECK(rig.drive().drive_state() == cia402::DriveState::kSwitchOnDisabled);
}
