// Contract tests of CanopenPanTilt: the real SocketCanBus over an AF_UNIX SOCK_SEQPACKET socketpair
// against two simulated CiA 402 drives (pan node 5, tilt node 6). One thread alternates
// pan_tilt.service(0) and sim.step(now) with a ManualClock advanced 1 ms per round: deterministic.
#include <cmath>
#include <cstring>

#include "hybridloc/hal/canopen_pan_tilt.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/sim/sim_cia402_drive.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::sim;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Rig {
  ManualClock clock;
  SocketCanBus bus;
  SimCanBus* sim = nullptr;
  CanopenPanTilt* pt = nullptr;
  explicit Rig(const CanopenPanTiltConfig& config = CanopenPanTiltConfig()) {
    int fds[2];
    CHECK(make_can_socketpair(fds));
    CHECK(bus.adopt(fds[0]) == Status::kOk);
    sim = new SimCanBus(fds[1]);
    SimCia402Config pan;
    pan.node = 5;
    SimCia402Config tilt;
    tilt.node = 6;
    sim->add_drive(pan);
    sim->add_drive(tilt);
    sim->power_on(0);
    pt = new CanopenPanTilt(bus, clock, config);
  }
  ~Rig() {
    delete pt;
    delete sim;
  }
  SimCia402Drive& pan() { return *sim->drive(5); }
  SimCia402Drive& tilt() { return *sim->drive(6); }
  void round() {
    (void)pt->service(0);  // bus failures show in pt->status(), which the tests check
    sim->step(clock.now_us());
    clock.advance_us(1000);
  }
  void run_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) round();
  }
  // Runs until the pan/tilt is not busy (at most max_ms of simulated time); true when it settled.
  bool settle(std::uint32_t max_ms = 5000) {
    for (std::uint32_t i = 0; i < max_ms; ++i) {
      round();
      if (!pt->busy()) return true;
    }
    return false;
  }
  bool run_until(PanTiltState s, std::uint32_t max_ms = 5000) {
    for (std::uint32_t i = 0; i < max_ms; ++i) {
      round();
      if (pt->status().state == s) return true;
    }
    return false;
  }
  void bring_up() {
    CHECK(pt->enable() == Status::kOk);
    CHECK(settle());
    CHECK_EQUAL(static_cast<int>(PanTiltState::kReady), static_cast<int>(pt->status().state));
  }
  bool message_has(const char* text) const { return std::strstr(pt->status().message, text) != nullptr; }
};

}  // namespace

TEST_GROUP(CanopenPanTilt){};

TEST(CanopenPanTilt, EnableRightAfterStartOnAClockFarFromZeroBringsTheAxesUp) {
  // A real clock reads days or years since boot: enable() before the first service() must time
  // its bring-up from now, not from 0 (it once declared "no boot-up" at the first service()).
  Rig rig;
  rig.clock.set_us(3600ull * 24 * 365 * 1000000);
  rig.sim->power_on(rig.clock.now_us());
  CHECK(rig.pt->enable() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kReady), static_cast<int>(rig.pt->status().state));
  STRCMP_EQUAL("", rig.pt->status().message);
}

TEST(CanopenPanTilt, BringUpConfiguresAndEnablesBothDrives) {
  Rig rig;
  rig.bring_up();
  for (SimCia402Drive* d : {&rig.pan(), &rig.tilt()}) {
    CHECK(d->drive_state() == cia402::DriveState::kOperationEnabled);
    CHECK(d->nmt_state() == canopen::NmtState::kOperational);
    CHECK_EQUAL(1, d->mode_display());
    CHECK_EQUAL(100, d->heartbeat_ms());
  }
  CHECK_EQUAL(2u, rig.pt->status().counters.bring_ups);
  rig.run_ms(300);
  CHECK(rig.pt->canopen_axis(PanTiltAxis::kPan).heartbeat_ok);
  CHECK(rig.pt->canopen_axis(PanTiltAxis::kTilt).heartbeat_ok);
  CHECK(rig.pt->status().axes[0].link_ok);  // the generic view says the same
  CHECK(rig.pt->status().axes[1].link_ok);
}

TEST(CanopenPanTilt, MoveReachesTheTargetAndReadsItBack) {
  Rig rig;
  rig.bring_up();
  CHECK(rig.pt->move_to(30 * kDeg, -10 * kDeg) == Status::kOk);
  CHECK(rig.pt->busy());
  CHECK(rig.settle());
  const PanTiltStatus& s = rig.pt->status();
  CHECK_EQUAL(static_cast<int>(PanTiltState::kReady), static_cast<int>(s.state));
  DOUBLES_EQUAL(30 * kDeg, s.axes[0].position_rad, 2e-4);
  DOUBLES_EQUAL(-10 * kDeg, s.axes[1].position_rad, 2e-4);
  DOUBLES_EQUAL(30 * kDeg * 10000.0, rig.pan().position(), 1.0);
  CHECK_EQUAL(2u, s.counters.moves_done);
  CHECK(rig.pt->home() == Status::kOk);
  CHECK(rig.settle());
  DOUBLES_EQUAL(0.0, rig.pt->status().axes[0].position_rad, 2e-4);
  DOUBLES_EQUAL(0.0, rig.pt->status().axes[1].position_rad, 2e-4);
}

TEST(CanopenPanTilt, MovesOutsideTheLimitsOrBeforeEnableAreRefused) {
  Rig rig;
  CHECK(rig.pt->move_to(0.0, 0.0) == Status::kDeviceUnavailable);
  rig.bring_up();
  CHECK(rig.pt->move_to(175 * kDeg, 0.0) == Status::kOutOfRange);
  CHECK(rig.pt->move_to(0.0, -31 * kDeg) == Status::kOutOfRange);
  CHECK(rig.pt->move_to(NAN, 0.0) == Status::kNonFiniteInput);
  CHECK(rig.pt->move_to(0.1, 0.1) == Status::kOk);
  CHECK(rig.pt->move_to(0.2, 0.1) == Status::kInvalidArgument);  // busy
  CHECK(rig.settle());
}

TEST(CanopenPanTilt, UnansweredNodeIsReportedAfterTheBootTimeout) {
  CanopenPanTiltConfig config;
  config.axes[1].node = 7;  // nobody there
  Rig rig(config);
  CHECK(rig.pt->enable() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kNoResponse), static_cast<int>(rig.pt->status().state));
  CHECK(rig.pt->status().error == Status::kTimeout);
  CHECK_TEXT(rig.message_has("node 7 does not answer"), rig.pt->status().message);
}

TEST(CanopenPanTilt, SdoTimeoutIsReportedAndEnableRecovers) {
  Rig rig;
  rig.bring_up();
  rig.tilt().set_sdo_silent(true);
  CHECK(rig.pt->move_to(0.1, 0.1) == Status::kOk);
  CHECK(rig.run_until(PanTiltState::kNoResponse));
  CHECK_TEXT(rig.message_has("node 6 does not answer (SDO timeout"), rig.pt->status().message);
  CHECK_EQUAL(1u, rig.pt->status().counters.sdo_timeouts);
  rig.tilt().set_sdo_silent(false);
  rig.bring_up();
}

TEST(CanopenPanTilt, SdoAbortIsDecodedIntoTheMessage) {
  Rig rig;
  rig.pan().set_abort_object(0x6081, canopen::kSdoAbortValueTooHigh);
  CHECK(rig.pt->enable() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kFault), static_cast<int>(rig.pt->status().state));
  CHECK_TEXT(rig.message_has("node 5: SDO abort 0x06090031 on 0x6081"), rig.pt->status().message);
  CHECK_TEXT(rig.message_has(canopen::sdo_abort_text(canopen::kSdoAbortValueTooHigh)),
             rig.pt->status().message);
  CHECK_EQUAL(canopen::kSdoAbortValueTooHigh, rig.pt->canopen_axis(PanTiltAxis::kPan).last_abort_code);
  rig.pan().set_abort_object(0, 0);
  rig.bring_up();
}

TEST(CanopenPanTilt, SilentModeChangeFailureIsCaughtByTheReadBack) {
  Rig rig;
  rig.pan().set_ignore_mode_change(true);
  CHECK(rig.pt->enable() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kFault), static_cast<int>(rig.pt->status().state));
  CHECK_TEXT(rig.message_has("mode of operation did not change"), rig.pt->status().message);
}

TEST(CanopenPanTilt, HeartbeatLossIsReportedAndRecoversWhenItReturns) {
  Rig rig;
  rig.bring_up();
  rig.tilt().set_heartbeat_paused(true);
  CHECK(rig.run_until(PanTiltState::kNoResponse, 1000));
  CHECK_TEXT(rig.message_has("node 6: heartbeat lost"), rig.pt->status().message);
  CHECK_EQUAL(1u, rig.pt->status().counters.heartbeat_losses);
  rig.tilt().set_heartbeat_paused(false);
  CHECK(rig.run_until(PanTiltState::kReady, 2000));
}

TEST(CanopenPanTilt, DriveFaultWithEmcyIsReportedAndEnableResetsIt) {
  Rig rig;
  rig.bring_up();
  rig.pan().inject_fault(0x4310, rig.clock.now_us());
  CHECK(rig.run_until(PanTiltState::kFault, 1000));
  CHECK_EQUAL(0x4310, rig.pt->canopen_axis(PanTiltAxis::kPan).last_emcy_code);
  CHECK_EQUAL(0x4310u, rig.pt->status().axes[0].fault_code);
  CHECK_TEXT(rig.message_has("EMCY 0x4310"), rig.pt->status().message);
  CHECK(rig.pt->status().counters.emcy_received >= 1);
  rig.bring_up();
  CHECK(rig.pan().drive_state() == cia402::DriveState::kOperationEnabled);
  CHECK(rig.pt->move_to(0.2, 0.0) == Status::kOk);
  CHECK(rig.settle());
  DOUBLES_EQUAL(0.2, rig.pt->status().axes[0].position_rad, 2e-4);
}

TEST(CanopenPanTilt, FollowingErrorDuringAMoveFailsTheMove) {
  Rig rig;
  rig.bring_up();
  CHECK(rig.pt->move_to(1.0, 0.0) == Status::kOk);
  rig.run_ms(100);
  rig.pan().inject_following_error(rig.clock.now_us());
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kFault), static_cast<int>(rig.pt->status().state));
  CHECK_EQUAL(0x8611, rig.pt->canopen_axis(PanTiltAxis::kPan).last_emcy_code);
  CHECK(rig.pt->status().counters.moves_failed >= 1);
  CHECK_TEXT(rig.message_has("node 5: move failed"), rig.pt->status().message);
  rig.bring_up();
}

TEST(CanopenPanTilt, BusOffSendsNothingUntilTheControllerRestartsThenBringsUpAgain) {
  Rig rig;
  rig.bring_up();
  rig.sim->inject_bus_off(rig.clock.now_us(), 400000);  // "restarted" after 400 ms
  CHECK(rig.run_until(PanTiltState::kBusOff, 100));
  CHECK_TEXT(rig.message_has("CAN bus-off"), rig.pt->status().message);
  const std::uint32_t records_in = rig.sim->counters().records_in;
  // recover() runs every bus_recover_delay_ms (100) but the bus stays bus-off: nothing is sent.
  rig.run_ms(350);
  CHECK(rig.sim->bus_off());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kBusOff), static_cast<int>(rig.pt->status().state));
  CHECK(rig.bus.state() == CanBusState::kBusOff);
  CHECK_EQUAL(records_in, rig.sim->counters().records_in);
  CHECK(rig.pt->busy());
  CHECK(rig.pt->move_to(0.1, 0.1) == Status::kDeviceUnavailable);
  CHECK(rig.run_until(PanTiltState::kReady, 3000));
  CHECK(!rig.sim->bus_off());
  const PanTiltCounters& c = rig.pt->status().counters;
  CHECK_EQUAL(1u, c.bus_offs);
  CHECK_EQUAL(1u, c.bus_recoveries);
  CHECK_EQUAL(4u, c.bring_ups);
  CHECK_EQUAL(1u, rig.bus.counters().recoveries);
  CHECK(rig.pt->move_to(0.1, 0.1) == Status::kOk);
  CHECK(rig.settle());
  DOUBLES_EQUAL(0.1, rig.pt->status().axes[1].position_rad, 2e-4);
}

TEST(CanopenPanTilt, BusOffEndsWhenFramesArriveAgainWithoutARestartedFrame) {
  Rig rig;
  rig.bring_up();
  rig.sim->inject_error_frame(0x040);  // the drives' heartbeats keep coming: the bus is back
  CHECK(rig.run_until(PanTiltState::kBusOff, 100));
  CHECK(rig.run_until(PanTiltState::kReady, 3000));
  CHECK_EQUAL(1u, rig.pt->status().counters.bus_recoveries);
}

TEST(CanopenPanTilt, CutCableEndsInAClearStatusWithoutAHang) {
  Rig rig;
  rig.bring_up();
  CHECK(rig.pt->move_to(0.5, 0.2) == Status::kOk);
  rig.run_ms(20);
  rig.sim->cut_cable();
  CHECK(rig.settle(2000));  // not busy: an adopted socket cannot be reopened
  const PanTiltStatus& s = rig.pt->status();
  CHECK_EQUAL(static_cast<int>(PanTiltState::kBusLost), static_cast<int>(s.state));
  CHECK(s.error == Status::kDeviceUnavailable);
  CHECK_TEXT(rig.message_has("CAN interface lost"), s.message);
  CHECK_TEXT(rig.message_has("cannot be reopened"), s.message);
  CHECK_EQUAL(1u, s.counters.bus_losses);
  CHECK(s.counters.moves_failed >= 1);
  CHECK(rig.bus.state() == CanBusState::kClosed);
  CHECK_EQUAL(1u, rig.bus.counters().device_losses);
  CHECK(rig.pt->move_to(0.0, 0.0) == Status::kDeviceUnavailable);
  rig.run_ms(300);  // retries go on, quietly
  CHECK_EQUAL(static_cast<int>(PanTiltState::kBusLost), static_cast<int>(rig.pt->status().state));
}

TEST(CanopenPanTilt, ConnectReadsStatusWithoutEnablingAndDisableSendsShutdown) {
  Rig rig;
  CHECK(rig.pt->connect() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kDisabled), static_cast<int>(rig.pt->status().state));
  rig.run_ms(200);
  for (SimCia402Drive* d : {&rig.pan(), &rig.tilt()}) {
    CHECK(d->drive_state() == cia402::DriveState::kSwitchOnDisabled);
    CHECK(d->nmt_state() == canopen::NmtState::kOperational);
    CHECK_EQUAL(0, d->controlword());
  }
  CHECK(rig.pt->canopen_axis(PanTiltAxis::kPan).drive_state == cia402::DriveState::kSwitchOnDisabled);
  CHECK(rig.pt->canopen_axis(PanTiltAxis::kTilt).heartbeat_ok);
  CHECK(rig.pt->disable() == Status::kOk);
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kDisabled), static_cast<int>(rig.pt->status().state));
  CHECK_EQUAL(cia402::kCwShutdown, rig.pan().controlword());
  CHECK(rig.pan().drive_state() == cia402::DriveState::kReadyToSwitchOn);
}

TEST(CanopenPanTilt, DriveRebootIsDetectedAndTheDriveBroughtUpAgain) {
  Rig rig;
  rig.bring_up();
  CHECK(rig.pt->move_to(0.3, 0.3) == Status::kOk);
  rig.run_ms(50);
  rig.tilt().reboot(rig.clock.now_us());
  CHECK(rig.settle());
  CHECK_EQUAL(static_cast<int>(PanTiltState::kReady), static_cast<int>(rig.pt->status().state));
  CHECK_EQUAL(1u, rig.pt->status().counters.reboots);
  CHECK_TEXT(rig.message_has("node 6 rebooted"), rig.pt->status().message);
  CHECK(rig.tilt().drive_state() == cia402::DriveState::kOperationEnabled);
  CHECK_EQUAL(100, rig.tilt().heartbeat_ms());
  CHECK(rig.pt->move_to(0.3, 0.3) == Status::kOk);
  CHECK(rig.settle());
  DOUBLES_EQUAL(0.3, rig.pt->status().axes[1].position_rad, 2e-4);
}

TEST(CanopenPanTilt, DriveRebootAndHeartbeatLossRecoveriesAllocateNothing) {
  static Rig* rig = nullptr;
  rig = new Rig();
  rig->bring_up();
  test::HeapGuard guard;
  rig->tilt().set_heartbeat_paused(true);
  const bool lost = rig->run_until(PanTiltState::kNoResponse, 1000);
  rig->tilt().set_heartbeat_paused(false);
  const bool back = rig->run_until(PanTiltState::kReady, 2000);
  rig->pan().reboot(rig->clock.now_us());
  rig->run_ms(20);
  const bool rebooted_back = rig->run_until(PanTiltState::kReady, 2000);
  const std::size_t allocations = guard.stop();
  CHECK(lost);
  CHECK(back);
  CHECK(rebooted_back);
  CHECK_EQUAL(1u, rig->pt->status().counters.heartbeat_losses);
  CHECK_EQUAL(1u, rig->pt->status().counters.reboots);
  CHECK_EQUAL(0u, allocations);
  delete rig;
}

TEST(CanopenPanTilt, SteadyStateServiceAndMovesAllocateNothing) {
  static Rig* rig = nullptr;
  rig = new Rig();
  rig->bring_up();
  test::HeapGuard guard;
  CHECK(rig->pt->move_to(0.5, 0.5) == Status::kOk);
  const bool settled = rig->settle();
  rig->run_ms(200);
  const std::size_t allocations = guard.stop();
  CHECK(settled);
  CHECK_EQUAL(0u, allocations);
  delete rig;
}
