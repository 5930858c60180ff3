// Opt-in: the SocketCanBus on a real kernel interface. Runs only where the kernel has AF_CAN and a
// `vcan0` interface exists (`ip link add dev vcan0 type vcan && ip link set up vcan0`); elsewhere it is
// reported as skipped (support/skip.h; its own ctest entry, contract_RealDeviceVcan).
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

#include "hybridloc/hal/socketcan_bus.h"
#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

bool have_vcan0() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd < 0) return false;
  ::close(fd);
  return if_nametoindex("vcan0") != 0;
}

}  // namespace

TEST_GROUP(RealDeviceVcan){};

TEST(RealDeviceVcan, SendsAndReceivesOnVcan0) {
  if (!have_vcan0()) HYBRIDLOC_SKIP_TEST("no vcan0 (or a kernel without AF_CAN)");
  SocketCanBus a;
  SocketCanBus b;
  CHECK(a.open("vcan0") == Status::kOk);
  CHECK(b.open("vcan0") == Status::kOk);
  const CanFilter only_585[] = {{0x585, 0x7FF}};
  CHECK(b.set_filters(only_585) == Status::kOk);
  const std::uint8_t other[] = {1};
  const std::uint8_t data[] = {0x4B, 0x41, 0x60, 0x00, 0x37, 0x06, 0x00, 0x00};
  CHECK(a.send(make_can_frame(0x123, other).value(), 100) == Status::kOk);
  CHECK(a.send(make_can_frame(0x585, data).value(), 100) == Status::kOk);
  CanFrame got;
  CHECK(b.receive(&got, 1000) == Status::kOk);
  CHECK(got == make_can_frame(0x585, data).value());
  CHECK(b.receive(&got, 10) == Status::kTimeout);
}

TEST_GROUP(SocketCanVcan){};

TEST(SocketCanVcan, MissingInterfaceIsKDeviceUnavailable) {
  SocketCanBus bus;
  CHECK(bus.open("hlnocan0") == Status::kDeviceUnavailable);
  CHECK(std::strlen(bus.last_message()) > 0);
}
