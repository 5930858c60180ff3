// Contract: TermiosSerialPort on a pseudo-terminal slave (the test holds the master side).
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <thread>

#include "hybridloc/hal/termios_serial_port.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

int g_master = -1;
char g_slave[128];
std::optional<TermiosSerialPort> g_port;

void on_alarm(int) {}

speed_t slave_speed() {
  termios tio{};
  tcgetattr(g_port->fd(), &tio);
  return cfgetospeed(&tio);
}

}  // namespace

TEST_GROUP(LaserSerialContract){void setup() override{g_master = posix_openpt(O_RDWR | O_NOCTTY);
CHECK(g_master >= 0);
CHECK(grantpt(g_master) == 0 && unlockpt(g_master) == 0);
CHECK(ptsname_r(g_master, g_slave, sizeof(g_slave)) == 0);
g_port.emplace();
}
void teardown() override {
  g_port.reset();
  if (g_master >= 0) ::close(g_master);
  g_master = -1;
}
}
;

TEST(LaserSerialContract, OpensRaw8N1AndSetsEveryStandardBaud) {
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 9600));
  termios tio{};
  CHECK(tcgetattr(g_port->fd(), &tio) == 0);
  LONGS_EQUAL(CS8, tio.c_cflag & CSIZE);
  LONGS_EQUAL(0, tio.c_cflag & (PARENB | CSTOPB | CRTSCTS));
  LONGS_EQUAL(0, tio.c_lflag & (ICANON | ECHO | ISIG));
  CHECK(slave_speed() == B9600);
  STATUS_EQUAL(Status::kOk, g_port->set_baud(500000));
  CHECK(slave_speed() == B500000);
  LONGS_EQUAL(500000, g_port->baud());
  STATUS_EQUAL(Status::kOk, g_port->set_baud(38400));
  CHECK(slave_speed() == B38400);
  STATUS_EQUAL(Status::kOk, g_port->set_baud(19200));
  CHECK(slave_speed() == B19200);
  STATUS_EQUAL(Status::kInvalidArgument, g_port->set_baud(115200));
  LONGS_EQUAL(19200, g_port->baud());
}

TEST(LaserSerialContract, MovesBytesBothWaysUnchanged) {
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 500000));
  const std::uint8_t out[] = {0x02, 0x00, 0x0A, 0x0D, 0x11,
                              0x13, 0x03, 0x7F, 0xFF, 0x00};  // control chars too
  const Result<std::size_t> w = g_port->write(out, 100);
  STATUS_EQUAL(Status::kOk, w.status());
  LONGS_EQUAL(sizeof(out), w.value());
  std::uint8_t got[32] = {};
  std::size_t n = 0;
  while (n < sizeof(out)) {
    const ssize_t r = ::read(g_master, got + n, sizeof(got) - n);
    CHECK(r > 0);
    n += static_cast<std::size_t>(r);
  }
  MEMCMP_EQUAL(out, got, sizeof(out));
  CHECK(::write(g_master, out, sizeof(out)) == static_cast<ssize_t>(sizeof(out)));
  std::uint8_t in[32] = {};
  n = 0;
  while (n < sizeof(out)) {
    const Result<std::size_t> r = g_port->read(Span<std::uint8_t>(in + n, sizeof(in) - n), 1000);
    STATUS_EQUAL(Status::kOk, r.status());
    n += r.value();
  }
  MEMCMP_EQUAL(out, in, sizeof(out));
}

TEST(LaserSerialContract, ReadTimesOutWhenTheLineIsQuiet) {
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 9600));
  std::uint8_t in[8];
  STATUS_EQUAL(Status::kTimeout, g_port->read(in, 20).status());
  LONGS_EQUAL(1, g_port->counters().read_timeouts);
  CHECK(g_port->is_open());
}

TEST(LaserSerialContract, HugeTimeoutReadReturnsTheDataThatIsThereOrArrives) {
  // 0xFFFFFFFF ms (~49.7 days) is above INT_MAX ms: the poll() timeout is clamped (poll_util,
  // tested in tests/hal/test_poll_util.cpp) instead of wrapping to -1 ("wait forever").
  constexpr std::uint32_t kHugeMs = 0xFFFFFFFFu;
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 9600));
  const std::uint8_t first[] = {0x02, 0x80};
  CHECK(::write(g_master, first, sizeof(first)) == static_cast<ssize_t>(sizeof(first)));
  std::uint8_t in[8] = {};
  std::size_t n = 0;
  while (n < sizeof(first)) {  // data already there
    const Result<std::size_t> r = g_port->read(Span<std::uint8_t>(in + n, sizeof(in) - n), kHugeMs);
    STATUS_EQUAL(Status::kOk, r.status());
    n += r.value();
  }
  MEMCMP_EQUAL(first, in, sizeof(first));
  // Data that arrives while the port waits in poll() with the clamped timeout.
  const std::uint8_t later = 0xA5;
  std::thread writer([later] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)::write(g_master, &later, 1);
  });
  const Result<std::size_t> r = g_port->read(in, kHugeMs);
  writer.join();
  STATUS_EQUAL(Status::kOk, r.status());
  LONGS_EQUAL(1, r.value());
  LONGS_EQUAL(0xA5, in[0]);
  LONGS_EQUAL(0, g_port->counters().read_timeouts);
}

TEST(LaserSerialContract, SignalDuringAWaitRetriesInsteadOfFailing) {
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 9600));
  struct sigaction sa {};
  struct sigaction old {};
  sa.sa_handler = on_alarm;
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR
  sigemptyset(&sa.sa_mask);
  CHECK(sigaction(SIGALRM, &sa, &old) == 0);
  // One signal to this thread (not to whichever thread the process has), 20 ms into a 300 ms wait.
  sigevent ev{};
  ev.sigev_notify = SIGEV_THREAD_ID;
  ev.sigev_signo = SIGALRM;
  ev._sigev_un._tid = static_cast<pid_t>(::gettid());
  timer_t timer{};
  CHECK(timer_create(CLOCK_MONOTONIC, &ev, &timer) == 0);
  itimerspec t{};
  t.it_value.tv_nsec = 20000000;
  CHECK(timer_settime(timer, 0, &t, nullptr) == 0);
  std::uint8_t in[8];
  const Status s = g_port->read(in, 300).status();
  timer_delete(timer);
  sigaction(SIGALRM, &old, nullptr);
  STATUS_EQUAL(Status::kTimeout, s);  // not kIoError: the wait went on after the signal
  LONGS_EQUAL(1, g_port->counters().interrupted);
}

TEST(LaserSerialContract, HangUpIsDeviceUnavailableAndReopenWorks) {
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 9600));
  ::close(g_master);  // the other end goes away, like an unplugged USB adapter
  g_master = -1;
  std::uint8_t in[8];
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->read(in, 1000).status());
  CHECK(!g_port->is_open());
  LONGS_EQUAL(1, g_port->counters().disconnects);
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->read(in, 10).status());
  const std::uint8_t b = 0x55;
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->write(Span<const std::uint8_t>(&b, 1), 10).status());
  // A new device node (replug): the same object opens it.
  g_master = posix_openpt(O_RDWR | O_NOCTTY);
  CHECK(g_master >= 0 && grantpt(g_master) == 0 && unlockpt(g_master) == 0);
  CHECK(ptsname_r(g_master, g_slave, sizeof(g_slave)) == 0);
  STATUS_EQUAL(Status::kOk, g_port->open(g_slave, 500000));
  CHECK(::write(g_master, &b, 1) == 1);
  const Result<std::size_t> r = g_port->read(in, 1000);
  STATUS_EQUAL(Status::kOk, r.status());
  LONGS_EQUAL(0x55, in[0]);
  LONGS_EQUAL(2, g_port->counters().opens);
}

TEST(LaserSerialContract, BadArgumentsAndMissingDevicesAreClearErrors) {
  STATUS_EQUAL(Status::kInvalidArgument, g_port->open(nullptr, 9600));
  STATUS_EQUAL(Status::kInvalidArgument, g_port->open("", 9600));
  STATUS_EQUAL(Status::kInvalidArgument, g_port->open(g_slave, 115200));
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->open("/dev/hybridloc-no-such-tty", 9600));
  STATUS_EQUAL(Status::kInvalidArgument, g_port->open("/dev/null", 9600));  // not a tty
  CHECK(!g_port->is_open());
  std::uint8_t in[4];
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->read(in, 10).status());
  STATUS_EQUAL(Status::kInvalidArgument, g_port->read(Span<std::uint8_t>(), 10).status());
  STATUS_EQUAL(Status::kDeviceUnavailable, g_port->set_baud(9600));
  LONGS_EQUAL(5, g_port->counters().open_failures);
}
