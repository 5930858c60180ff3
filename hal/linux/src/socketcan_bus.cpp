#include "hybridloc/hal/socketcan_bus.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hybridloc/hal/can_error.h"
#include "poll_util.h"

namespace hybridloc::hal {

namespace {

static_assert(sizeof(struct can_frame) == kCanRecordBytes, "the record codec matches the kernel");

// send() with MSG_NOSIGNAL: a peer that went away is EPIPE, never a SIGPIPE.
long real_write(int fd, const void* buf, std::size_t n) {
  const ssize_t r = ::send(fd, buf, n, MSG_NOSIGNAL);
  if (r < 0 && errno == ENOTSOCK) return static_cast<long>(::write(fd, buf, n));
  return static_cast<long>(r);
}
long real_read(int fd, void* buf, std::size_t n) {
  return static_cast<long>(::read(fd, buf, n));
}
// Like poll(): -1 with errno on failure (linux_io::poll_one returns -errno and retries EINTR).
int real_poll_one(int fd, short events, int timeout_ms, short* revents) {
  const int r = linux_io::poll_one(fd, events, timeout_ms, revents);
  if (r < 0) {
    errno = -r;
    return -1;
  }
  return r;
}

const SocketCanSyscalls kRealSyscalls{real_write, real_read, real_poll_one};

// The peer of an adopted socket closed its end (the cut cable of the socketpair bus).
bool is_peer_gone(int err) {
  return err == EPIPE || err == ECONNRESET || err == ENOTCONN;
}

// Reads larger than a record are detected (and refused) with this buffer.
constexpr std::size_t kReadBufferBytes = 2 * kCanRecordBytes;

}  // namespace

const SocketCanSyscalls& default_socketcan_syscalls() {
  return kRealSyscalls;
}

SocketCanBus::SocketCanBus(const SocketCanConfig& config, const SocketCanSyscalls* syscalls)
    : config_(config), sys_(syscalls != nullptr ? syscalls : &kRealSyscalls) {}

SocketCanBus::~SocketCanBus() {
  close();
}

int SocketCanBus::remaining_ms(std::uint64_t deadline_us) const {
  return linux_io::remaining_ms(clock_.now_us(), deadline_us);
}

std::uint64_t SocketCanBus::deadline_us(std::uint32_t timeout_ms) const {
  return clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
}

Status SocketCanBus::lose_device(const char* what, int err) {
  ++counters_.io_errors;
  ++counters_.device_losses;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanBusState::kClosed;
  const char* sep = err != 0 ? ": " : "";
  const char* why = err != 0 ? strerror(err) : "";
  if (adopted_) {
    snprintf(message_, sizeof message_, "%s: the adopted socket is closed%s%s", what, sep, why);
  } else {
    snprintf(message_, sizeof message_, "%s: CAN interface '%s' is gone%s%s", what, ifname_, sep, why);
  }
  return Status::kDeviceUnavailable;
}

Status SocketCanBus::fail(Status s, const char* what, int err) {
  if (err != 0) {
    snprintf(message_, sizeof message_, "%s (%s)", what, strerror(err));
  } else {
    snprintf(message_, sizeof message_, "%s", what);
  }
  return s;
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanBusState::kClosed;
  adopted_ = false;
  awaiting_restart_ = false;
}

Status SocketCanBus::open(const char* ifname) {
  if (ifname == nullptr || ifname[0] == '\0' || strlen(ifname) >= kCanIfaceNameCapacity ||
      strlen(ifname) >= IFNAMSIZ) {
    return fail(Status::kInvalidArgument, "bad CAN interface name", 0);
  }
  close();
  adopted_ = false;
  snprintf(ifname_, sizeof ifname_, "%s", ifname);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      return fail(Status::kDeviceUnavailable, "this kernel has no SocketCAN (AF_CAN)", err);
    }
    return fail(Status::kIoError, "socket(PF_CAN) failed", err);
  }
  ifreq ifr{};
  snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd);
    char what[64];
    snprintf(what, sizeof what, "no CAN interface '%s'", ifname);
    return fail(Status::kDeviceUnavailable, what, err);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    ::close(fd);
    return fail(err == ENODEV || err == ENETDOWN ? Status::kDeviceUnavailable : Status::kIoError,
                "bind to the CAN interface failed", err);
  }
  fd_ = fd;
  const can_err_mask_t err_mask = config_.receive_error_frames ? CAN_ERR_MASK : 0;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    const int err = errno;
    close();
    return fail(Status::kIoError, "CAN_RAW_ERR_FILTER failed", err);
  }
  const Status s = apply_kernel_filters();
  if (s != Status::kOk) {
    close();
    return s;
  }
  state_ = CanBusState::kActive;
  message_[0] = '\0';
  return Status::kOk;
}

Status SocketCanBus::adopt(int fd) {
  if (fd < 0) return fail(Status::kInvalidArgument, "bad file descriptor", 0);
  close();
  const int flags = ::fcntl(fd, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    return fail(Status::kIoError, "cannot make the socket non-blocking", errno);
  }
  fd_ = fd;
  adopted_ = true;
  ifname_[0] = '\0';
  state_ = CanBusState::kActive;
  message_[0] = '\0';
  return Status::kOk;
}

Status SocketCanBus::apply_kernel_filters() {
  if (adopted_ || fd_ < 0) return Status::kOk;
  can_filter kf[kCanMaxFilters] = {};
  std::size_t n = filter_count_;
  for (std::size_t i = 0; i < n; ++i) {
    kf[i].can_id = filters_[i].id;
    kf[i].can_mask = filters_[i].mask;
  }
  if (n == 0) n = 1;  // id 0, mask 0: everything passes
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf, static_cast<socklen_t>(n * sizeof(can_filter))) <
      0) {
    return fail(Status::kIoError, "CAN_RAW_FILTER failed", errno);
  }
  return Status::kOk;
}

Status SocketCanBus::do_set_filters(Span<const CanFilter> filters) {
  for (std::size_t i = 0; i < filters.size(); ++i) filters_[i] = filters[i];
  filter_count_ = filters.size();
  return apply_kernel_filters();
}

bool SocketCanBus::passes_filters(const CanFrame& frame) const {
  if (frame.error) return config_.receive_error_frames;
  if (filter_count_ == 0) return true;
  for (std::size_t i = 0; i < filter_count_; ++i) {
    if (can_filter_matches(filters_[i], frame)) return true;
  }
  return false;
}

void SocketCanBus::leave_bus_off() {
  awaiting_restart_ = false;
  if (state_ == CanBusState::kBusOff) {
    ++counters_.recoveries;
    message_[0] = '\0';
  }
  state_ = CanBusState::kActive;
}

void SocketCanBus::note_error_frame(const CanFrame& frame) {
  ++counters_.error_frames;
  const Result<CanErrorInfo> info = decode_can_error(frame);
  if (!info.ok()) return;
  if (info->bus_off) {
    if (state_ != CanBusState::kBusOff) ++counters_.bus_off_events;
    state_ = CanBusState::kBusOff;
    (void)fail(Status::kDeviceUnavailable, "CAN controller is bus-off", 0);
  } else if (info->restarted) {
    leave_bus_off();
  } else if (info->passive && state_ == CanBusState::kActive) {
    state_ = CanBusState::kPassive;
  }
}

Status SocketCanBus::do_send(const CanFrame& frame, std::uint32_t timeout_ms) {
  if (fd_ < 0) return Status::kDeviceUnavailable;
  if (state_ == CanBusState::kBusOff) return Status::kDeviceUnavailable;
  std::uint8_t record[kCanRecordBytes];
  HL_TRY(encode_can_record(frame, Span<std::uint8_t>(record, sizeof record)));
  const std::uint64_t deadline = deadline_us(timeout_ms);
  std::uint8_t enobufs_retries = 0;
  for (;;) {
    const long n = sys_->write_fn(fd_, record, sizeof record);
    if (n == static_cast<long>(sizeof record)) {
      ++counters_.tx_frames;
      return Status::kOk;
    }
    if (n >= 0) {
      ++counters_.io_errors;
      return fail(Status::kIoError, "short write of a CAN record", 0);
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN || err == EWOULDBLOCK) {
      const int left = remaining_ms(deadline);
      short revents = 0;
      if (left == 0 || sys_->poll_one(fd_, POLLOUT, left, &revents) == 0) {
        ++counters_.tx_timeouts;
        return Status::kTimeout;
      }
      continue;
    }
    if (err == ENOBUFS) {
      ++counters_.tx_enobufs;
      const int left = remaining_ms(deadline);
      if (enobufs_retries >= config_.enobufs_max_retries || left == 0) {
        ++counters_.tx_timeouts;
        return fail(Status::kTimeout, "CAN transmit queue stays full (ENOBUFS)", 0);
      }
      std::uint32_t wait = config_.enobufs_backoff_ms << enobufs_retries;
      if (wait == 0) wait = 1;
      if (wait > static_cast<std::uint32_t>(left)) wait = static_cast<std::uint32_t>(left);
      ++enobufs_retries;
      sys_->poll_one(-1, 0, static_cast<int>(wait), nullptr);  // back off: a sleep, never a spin
      continue;
    }
    if (linux_io::is_device_gone(err) || is_peer_gone(err)) return lose_device("write failed", err);
    ++counters_.io_errors;
    return fail(Status::kIoError, "write to the CAN socket failed", err);
  }
}

Status SocketCanBus::do_receive(CanFrame& out, std::uint32_t timeout_ms) {
  if (fd_ < 0) return Status::kDeviceUnavailable;
  const std::uint64_t deadline = deadline_us(timeout_ms);
  std::uint8_t buf[kReadBufferBytes];
  for (;;) {
    const long n = sys_->read_fn(fd_, buf, sizeof buf);
    if (n == static_cast<long>(kCanRecordBytes)) {
      const Result<CanFrame> f = decode_can_record(Span<const std::uint8_t>(buf, kCanRecordBytes));
      if (!f.ok()) {
        ++counters_.rx_bad_records;
      } else if (!passes_filters(f.value())) {
        ++counters_.rx_filtered;
      } else {
        if (f->error) {
          note_error_frame(f.value());
        } else if (state_ == CanBusState::kBusOff) {
          leave_bus_off();  // a frame came in: the controller is back on the bus
        }
        ++counters_.rx_frames;
        out = f.value();
        return Status::kOk;
      }
      if (remaining_ms(deadline) == 0 && timeout_ms > 0) return Status::kTimeout;
      continue;
    }
    if (n == 0) {
      (void)lose_device("the CAN socket was closed by its peer", 0);
      return Status::kIoError;
    }
    if (n > 0) {
      ++counters_.rx_bad_records;  // not exactly one record
      continue;
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN || err == EWOULDBLOCK) {
      const int left = remaining_ms(deadline);
      if (left == 0) return Status::kTimeout;
      short revents = 0;
      const int r = sys_->poll_one(fd_, POLLIN, left, &revents);
      if (r == 0) return Status::kTimeout;
      if (r > 0 && (revents & POLLIN) == 0 && (revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
        (void)lose_device("the CAN socket hung up", 0);
        return Status::kIoError;
      }
      continue;
    }
    if (linux_io::is_device_gone(err) || is_peer_gone(err)) return lose_device("read failed", err);
    ++counters_.io_errors;
    return fail(Status::kIoError, "read from the CAN socket failed", err);
  }
}

Status SocketCanBus::do_recover() {
  if (state_ == CanBusState::kActive || state_ == CanBusState::kPassive) return Status::kOk;
  if (adopted_) {
    // Bus-off on the socketpair: the peer models the controller and says "restarted" (or sends a
    // frame) when it is back; there is nothing to reopen.
    if (fd_ >= 0) return Status::kOk;
    return fail(Status::kDeviceUnavailable, "the adopted CAN socket is gone: it cannot be reopened", 0);
  }
  if (ifname_[0] == '\0') return fail(Status::kDeviceUnavailable, "no CAN interface to reopen", 0);
  const bool was_bus_off = state_ == CanBusState::kBusOff;
  if (was_bus_off && awaiting_restart_ && fd_ >= 0) return Status::kOk;  // reopened once already
  char name[kCanIfaceNameCapacity];
  snprintf(name, sizeof name, "%s", ifname_);
  HL_TRY(open(name));
  if (was_bus_off) {
    awaiting_restart_ = true;
    // Reopening the socket does not restart the controller: the kernel does (restart-ms) or an
    // operator does (ip link set IFACE type can restart). Stay bus-off until it says so.
    state_ = CanBusState::kBusOff;
    (void)fail(Status::kDeviceUnavailable,
               "bus-off: waiting for the controller restart (ip link ... restart-ms 100)", 0);
    return Status::kOk;
  }
  ++counters_.recoveries;  // the interface came back after it was gone
  return Status::kOk;
}

}  // namespace hybridloc::hal
