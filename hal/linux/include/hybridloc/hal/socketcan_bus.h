// SocketCanBus: CanBus over a Linux SocketCAN raw socket (AF_CAN, CAN_RAW), or over any socket that
// carries one 16-byte `struct can_frame` record per message (an AF_UNIX SOCK_SEQPACKET socketpair
// end, used where the kernel has no AF_CAN). The read/write path is the same for both:
//   - non-blocking socket, every wait is a poll() bounded by the caller's timeout;
//   - exactly one 16-byte record per read and per write; other sizes and records that do not
//     decode are dropped and counted (rx_bad_records);
//   - a write refused with ENOBUFS (full transmit queue) is counted, then retried after a back-off
//     (backoff_ms, doubled per retry, within the timeout), at most enobufs_max_retries times: never a
//     spin; EAGAIN waits for POLLOUT;
//   - error frames are decoded with decode_can_error: bus-off -> kBusOff (send refused), restarted ->
//     kActive, error passive -> kPassive.
// Bus-off: reopening a socket does not restart a bus-off controller. recover() on a named interface
// reopens the socket (filters re-applied) but the state stays kBusOff until a "restarted" error
// frame (class 0x100) or any received frame shows the controller is back; the interface must be set
// up to restart by itself (`ip link set can0 type can restart-ms 100`) or restarted by hand
// (`ip link set can0 type can restart`). On an adopted fd recover() reopens nothing: the peer
// models the controller and ends bus-off the same way (the simulator sends "restarted").
// Device gone (ENODEV/ENETDOWN/ENXIO/EIO, or the peer of an adopted socket closed it): the socket is
// closed, state -> kClosed, counted (device_losses), last_message() says so. recover() reopens a
// named interface (kDeviceUnavailable while it is still missing); an adopted fd cannot be reopened:
// recover() returns kDeviceUnavailable and says so.
// Filters: on a named interface CAN_RAW_FILTER (kernel); on an adopted fd in software, same rule.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/hal/can_bus.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal {

struct SocketCanConfig {
  bool receive_error_frames = true;      // CAN_RAW_ERR_FILTER = all error classes
  std::uint32_t enobufs_backoff_ms = 1;  // first back-off after ENOBUFS, doubled per retry
  std::uint8_t enobufs_max_retries = 6;  // then kTimeout
};

// The system calls on the socket, replaceable for fault injection in tests (nullptr = the real ones).
// Each returns like the libc call (-1 and errno on failure). `poll_one` with fd < 0 just sleeps.
struct SocketCanSyscalls {
  long (*write_fn)(int fd, const void* buf, std::size_t n);
  long (*read_fn)(int fd, void* buf, std::size_t n);
  int (*poll_one)(int fd, short events, int timeout_ms, short* revents);
};
// The real ones (write, read, poll).
const SocketCanSyscalls& default_socketcan_syscalls();

inline constexpr std::size_t kSocketCanMessageCapacity = 96;  // last_message() buffer, bytes

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(const SocketCanConfig& config = SocketCanConfig(),
                        const SocketCanSyscalls* syscalls = nullptr);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // socket(PF_CAN, SOCK_RAW, CAN_RAW) + SIOCGIFINDEX + bind + filters. kDeviceUnavailable when the
  // kernel has no AF_CAN or there is no such interface (last_message() says which);
  // kInvalidArgument for an empty or too long name; kIoError for other failures.
  Status open(const char* ifname);
  // Takes ownership of an already-open socket (made non-blocking). kInvalidArgument for fd < 0.
  Status adopt(int fd);
  void close();

  int fd() const { return fd_; }
  bool adopted() const { return adopted_; }
  const char* interface_name() const { return ifname_; }  // "" when adopted
  // The last failure in words ("" when none), e.g. "no CAN interface 'can0' (No such device)".
  const char* last_message() const override { return message_; }

  CanBusState state() const override { return state_; }
  const CanBusCounters& counters() const override { return counters_; }

 private:
  Status do_send(const CanFrame& frame, std::uint32_t timeout_ms) override;
  Status do_receive(CanFrame& out, std::uint32_t timeout_ms) override;
  Status do_set_filters(Span<const CanFilter> filters) override;
  Status do_recover() override;

  Status apply_kernel_filters();
  bool passes_filters(const CanFrame& frame) const;
  void note_error_frame(const CanFrame& frame);
  Status fail(Status s, const char* what, int err);
  Status lose_device(const char* what, int err);
  void leave_bus_off();
  bool awaiting_restart_ = false;  // reopened after a bus-off, waiting for the controller
  int remaining_ms(std::uint64_t deadline_us) const;
  std::uint64_t deadline_us(std::uint32_t timeout_ms) const;

  SocketCanConfig config_;
  const SocketCanSyscalls* sys_;
  MonotonicClock clock_;
  int fd_ = -1;
  bool adopted_ = false;
  CanBusState state_ = CanBusState::kClosed;
  CanFilter filters_[kCanMaxFilters] = {};
  std::size_t filter_count_ = 0;
  char ifname_[kCanIfaceNameCapacity] = {};
  char message_[kSocketCanMessageCapacity] = {};
  CanBusCounters counters_;
};

}  // namespace hybridloc::hal
