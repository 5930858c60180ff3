// SocketCanBus read/write path over an AF_UNIX SOCK_SEQPACKET socketpair (the same code that runs on
// an AF_CAN socket), with the peer end written and read by hand, plus ENOBUFS injected through the
// syscall seam.
#include "hybridloc/hal/socketcan_bus.h"

#include <errno.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

#include "hybridloc/hal/candump.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

using test::frame;

void peer_write(int fd, const CanFrame& f) {
  std::uint8_t rec[kCanRecordBytes];
  CHECK(encode_can_record(f, rec) == Status::kOk);
  CHECK(::write(fd, rec, sizeof rec) == static_cast<ssize_t>(sizeof rec));
}

CanFrame peer_read(int fd) {
  std::uint8_t rec[kCanRecordBytes];
  CHECK(::read(fd, rec, sizeof rec) == static_cast<ssize_t>(sizeof rec));
  const Result<CanFrame> f = decode_can_record(Span<const std::uint8_t>(rec, sizeof rec));
  CHECK(f.ok());
  return f.value();
}

// ENOBUFS injection: the first `enobufs_left` writes fail with ENOBUFS; sleeps are counted.
int g_enobufs_left = 0;
int g_sleeps = 0;
long enobufs_write(int fd, const void* buf, std::size_t n) {
  if (g_enobufs_left > 0) {
    --g_enobufs_left;
    errno = ENOBUFS;
    return -1;
  }
  return static_cast<long>(::write(fd, buf, n));
}
long enodev_write(int, const void*, std::size_t) {
  errno = ENODEV;
  return -1;
}
int counting_poll(int fd, short events, int timeout_ms, short* revents) {
  if (fd < 0) ++g_sleeps;
  return default_socketcan_syscalls().poll_one(fd, events, timeout_ms, revents);
}

}  // namespace

TEST_GROUP(SocketCanBus) {
  int fds[2] = {-1, -1};
  void setup() override {
    CHECK(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds) == 0);
  }
  void teardown() override {
    if (fds[1] >= 0) ::close(fds[1]);
  }
};

TEST(SocketCanBus, SendsAndReceivesRecordsOverASocketpair) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  CHECK(bus.state() == CanBusState::kActive);
  CHECK(bus.send(frame("605#4041600000000000"), 10) == Status::kOk);
  CHECK(peer_read(fds[1]) == frame("605#4041600000000000"));
  peer_write(fds[1], frame("585#4B41600037060000"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(got == frame("585#4B41600037060000"));
  CHECK_EQUAL(1u, bus.counters().tx_frames);
  CHECK_EQUAL(1u, bus.counters().rx_frames);
}

TEST(SocketCanBus, ReceiveTimesOutWhenNothingComes) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  CanFrame got;
  CHECK(bus.receive(&got, 0) == Status::kTimeout);
  CHECK(bus.receive(&got, 5) == Status::kTimeout);
  CHECK(bus.receive(nullptr, 5) == Status::kInvalidArgument);
}

TEST(SocketCanBus, RecordsThatAreNotSixteenBytesAreDroppedAndCounted) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  const std::uint8_t short_rec[10] = {};
  std::uint8_t long_rec[24] = {};
  long_rec[0] = 0x05;
  std::uint8_t bad_len[kCanRecordBytes] = {0x05, 0x06, 0, 0, 9};  // length 9: not a frame
  CHECK(::write(fds[1], short_rec, sizeof short_rec) == 10);
  CHECK(::write(fds[1], long_rec, sizeof long_rec) == 24);
  CHECK(::write(fds[1], bad_len, sizeof bad_len) == 16);
  peer_write(fds[1], frame("705#05"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(got == frame("705#05"));
  CHECK_EQUAL(3u, bus.counters().rx_bad_records);
}

TEST(SocketCanBus, SoftwareFiltersPassOnlyMatchingIds) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  const CanFilter filters[] = {{0x585, 0x7FF}, {0x700, 0x780}};
  CHECK(bus.set_filters(filters) == Status::kOk);
  peer_write(fds[1], frame("123#01"));
  peer_write(fds[1], frame("705#05"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(got == frame("705#05"));
  CHECK_EQUAL(1u, bus.counters().rx_filtered);
  CanFilter too_many[kCanMaxFilters + 1] = {};
  CHECK(bus.set_filters(too_many) == Status::kCapacityExceeded);
}

TEST(SocketCanBus, BusOffStaysUntilTheControllerSaysRestartedAfterRecover) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  peer_write(fds[1], frame("20000040#0000000000000000"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(got.error);
  CHECK(bus.state() == CanBusState::kBusOff);
  CHECK(bus.send(frame("000#0105"), 10) == Status::kDeviceUnavailable);
  CHECK_EQUAL(1u, bus.counters().bus_off_events);
  // recover() does not restart a controller: still bus-off, still refusing.
  CHECK(bus.recover() == Status::kOk);
  CHECK(bus.state() == CanBusState::kBusOff);
  CHECK(bus.send(frame("000#0105"), 10) == Status::kDeviceUnavailable);
  CHECK_EQUAL(0u, bus.counters().recoveries);
  peer_write(fds[1], frame("20000100#0000000000000000"));  // restarted
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(bus.state() == CanBusState::kActive);
  CHECK(bus.send(frame("000#0105"), 10) == Status::kOk);
  CHECK(peer_read(fds[1]) == frame("000#0105"));
  CHECK_EQUAL(1u, bus.counters().recoveries);
}

TEST(SocketCanBus, AnyReceivedFrameEndsBusOff) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  peer_write(fds[1], frame("20000040#0000000000000000"));
  peer_write(fds[1], frame("705#05"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(bus.state() == CanBusState::kBusOff);
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(got == frame("705#05"));
  CHECK(bus.state() == CanBusState::kActive);
  CHECK_EQUAL(1u, bus.counters().recoveries);
}

TEST(SocketCanBus, RestartedErrorFrameLeavesBusOff) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  peer_write(fds[1], frame("20000040#0000000000000000"));
  peer_write(fds[1], frame("20000100#0000000000000000"));
  CanFrame got;
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(bus.state() == CanBusState::kBusOff);
  CHECK(bus.receive(&got, 100) == Status::kOk);
  CHECK(bus.state() == CanBusState::kActive);
}

TEST(SocketCanBus, EnobufsIsCountedAndRetriedAfterABackOff) {
  SocketCanSyscalls sys = default_socketcan_syscalls();
  sys.write_fn = enobufs_write;
  sys.poll_one = counting_poll;
  SocketCanBus bus(SocketCanConfig(), &sys);
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  g_enobufs_left = 2;
  g_sleeps = 0;
  CHECK(bus.send(frame("000#0105"), 100) == Status::kOk);
  CHECK_EQUAL(2u, bus.counters().tx_enobufs);
  CHECK_EQUAL(2, g_sleeps);
  CHECK(peer_read(fds[1]) == frame("000#0105"));
}

TEST(SocketCanBus, PersistentEnobufsEndsInTimeoutAfterBoundedRetries) {
  SocketCanSyscalls sys = default_socketcan_syscalls();
  sys.write_fn = enobufs_write;
  sys.poll_one = counting_poll;
  SocketCanConfig config;
  config.enobufs_max_retries = 3;
  SocketCanBus bus(config, &sys);
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  g_enobufs_left = 1000;
  g_sleeps = 0;
  CHECK(bus.send(frame("000#0105"), 1000) == Status::kTimeout);
  CHECK_EQUAL(4u, bus.counters().tx_enobufs);
  CHECK_EQUAL(3, g_sleeps);
  CHECK_EQUAL(1u, bus.counters().tx_timeouts);
  g_enobufs_left = 0;
}

TEST(SocketCanBus, FullQueueTimesOutInsteadOfBlocking) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  Status s = Status::kOk;
  int sent = 0;
  while (s == Status::kOk && sent < 100000) {
    s = bus.send(frame("123#00"), 0);
    ++sent;
  }
  CHECK(s == Status::kTimeout);
  CHECK(bus.send(frame("123#00"), 2) == Status::kTimeout);
}

TEST(SocketCanBus, PeerGoneIsAnIoErrorAndClosesTheBus) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  ::close(fds[1]);
  fds[1] = -1;
  CanFrame got;
  CHECK(bus.receive(&got, 50) == Status::kIoError);
  CHECK(bus.state() == CanBusState::kClosed);
  CHECK_EQUAL(1u, bus.counters().device_losses);
  CHECK(std::strstr(bus.last_message(), "closed by its peer") != nullptr);
  CHECK(bus.send(frame("000#0105"), 10) == Status::kDeviceUnavailable);
  // An adopted socket cannot be reopened: said clearly.
  CHECK(bus.recover() == Status::kDeviceUnavailable);
  CHECK_TEXT(std::strstr(bus.last_message(), "cannot be reopened") != nullptr, bus.last_message());
}

TEST(SocketCanBus, WriteToAGonePeerClosesTheBusWithoutASignal) {
  SocketCanBus bus;
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  ::close(fds[1]);
  fds[1] = -1;
  CHECK(bus.send(frame("000#0105"), 10) == Status::kDeviceUnavailable);  // EPIPE, no SIGPIPE
  CHECK(bus.state() == CanBusState::kClosed);
  CHECK_EQUAL(1u, bus.counters().device_losses);
}

TEST(SocketCanBus, UnpluggedAdapterClosesTheBusWithAClearMessage) {
  SocketCanSyscalls sys = default_socketcan_syscalls();
  sys.write_fn = enodev_write;
  SocketCanBus bus(SocketCanConfig(), &sys);
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  CHECK(bus.send(frame("000#0105"), 10) == Status::kDeviceUnavailable);
  CHECK(bus.state() == CanBusState::kClosed);
  CHECK_EQUAL(1u, bus.counters().device_losses);
  CHECK_TEXT(std::strstr(bus.last_message(), "No such device") != nullptr, bus.last_message());
  CanFrame got;
  CHECK(bus.receive(&got, 0) == Status::kDeviceUnavailable);
}

TEST(SocketCanBus, InvalidFramesAndClosedBusAreRefused) {
  SocketCanBus bus;
  CanFrame bad;
  bad.id = 0x800;  // does not fit 11 bits
  CHECK(bus.send(frame("123#00"), 0) == Status::kDeviceUnavailable);
  CHECK(bus.adopt(fds[0]) == Status::kOk);
  CHECK(bus.send(bad, 0) == Status::kInvalidArgument);
  CHECK(bus.adopt(-1) == Status::kInvalidArgument);
}

TEST(SocketCanBus, MissingInterfaceIsAClearError) {
  SocketCanBus bus;
  const Status s = bus.open("hlnocan7");
  CHECK(s == Status::kDeviceUnavailable);
  CHECK(std::strlen(bus.last_message()) > 0);
  CHECK(bus.state() == CanBusState::kClosed);
  CHECK(bus.open("") == Status::kInvalidArgument);
  CHECK(bus.open("a_name_that_is_too_long") == Status::kInvalidArgument);
}
