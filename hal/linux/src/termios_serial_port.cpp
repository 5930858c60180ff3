#include "hybridloc/hal/termios_serial_port.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "poll_util.h"

namespace hybridloc::hal {

namespace {

speed_t speed_of(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 500000:
      return B500000;
    default:
      break;
  }
  return B0;
}

// After read() returned 0: EIO when the tty reports a hang-up, else EAGAIN (no data yet).
int hung_up(int fd) {
  pollfd p{};
  p.fd = fd;
  p.events = POLLIN;
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 ? EIO : EAGAIN;
}

Status configure(int fd, std::uint32_t baud) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return errno == ENOTTY ? Status::kInvalidArgument : Status::kIoError;
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1 with O_NONBLOCK: no data gives EAGAIN, so a 0 from read() means end of file (hang-up).
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = speed_of(baud);
  if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0) return Status::kInvalidArgument;
  if (tcsetattr(fd, TCSANOW, &tio) != 0)
    return linux_io::is_device_gone(errno) ? Status::kDeviceUnavailable : Status::kIoError;
  // Read back: a driver may refuse a speed silently.
  termios check{};
  if (tcgetattr(fd, &check) != 0) return Status::kIoError;
  if (cfgetospeed(&check) != speed || cfgetispeed(&check) != speed) return Status::kInvalidArgument;
  return Status::kOk;
}

}  // namespace

TermiosSerialPort::~TermiosSerialPort() {
  close_impl();
}

Status TermiosSerialPort::open_impl(const char* path, std::uint32_t baud) {
  int fd = -1;
  do {
    fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR && ++counters_.interrupted != 0);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENODEV || e == ENXIO || e == EIO || e == EACCES || e == EBUSY)
      return Status::kDeviceUnavailable;
    ++counters_.io_errors;
    return Status::kIoError;
  }
  const Status s = configure(fd, baud);
  if (s != Status::kOk) {
    ::close(fd);
    return s;
  }
  tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  return Status::kOk;
}

Status TermiosSerialPort::set_baud_impl(std::uint32_t baud) {
  const Status s = configure(fd_, baud);
  if (s == Status::kDeviceUnavailable) return lost_device();
  if (s == Status::kIoError) ++counters_.io_errors;
  return s;
}

Status TermiosSerialPort::lost_device() {
  ++counters_.disconnects;
  close_impl();
  return Status::kDeviceUnavailable;
}

Status TermiosSerialPort::wait(short events, std::uint64_t deadline_us) {
  for (;;) {
    // remaining_ms clamps: a timeout of weeks never wraps into poll's "wait forever".
    short revents = 0;
    const int r = linux_io::poll_one(fd_, events, linux_io::remaining_ms(clock_.now_us(), deadline_us),
                                     &revents, &counters_.interrupted);
    if (r < 0) {
      ++counters_.io_errors;
      return Status::kIoError;
    }
    if (r == 0) {
      if (clock_.now_us() >= deadline_us) return Status::kTimeout;
      continue;  // woke early (the clamp, or rounding): wait for what is left
    }
    if ((revents & events) != 0) return Status::kOk;  // data first: a hang-up is seen by the next call
    if ((revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) return lost_device();
  }
}

Result<std::size_t> TermiosSerialPort::read_impl(Span<std::uint8_t> buffer, std::uint32_t timeout_ms) {
  const std::uint64_t deadline_us = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  for (;;) {
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    if (n > 0) {
      counters_.bytes_read += static_cast<std::uint64_t>(n);
      return static_cast<std::size_t>(n);
    }
    const int e = n == 0 ? hung_up(fd_) : errno;
    if (e == EINTR) {
      ++counters_.interrupted;
      continue;
    }
    if (linux_io::is_device_gone(e)) return lost_device();
    if (e != EAGAIN && e != EWOULDBLOCK) {
      ++counters_.io_errors;
      return Status::kIoError;
    }
    const Status w = wait(POLLIN, deadline_us);
    if (w == Status::kTimeout) {
      ++counters_.read_timeouts;
      return Status::kTimeout;
    }
    if (w != Status::kOk) return w;
  }
}

Result<std::size_t> TermiosSerialPort::write_impl(Span<const std::uint8_t> bytes, std::uint32_t timeout_ms) {
  const std::uint64_t deadline_us = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      counters_.bytes_written += static_cast<std::uint64_t>(n);
      continue;
    }
    const int e = n < 0 ? errno : EAGAIN;
    if (e == EINTR) {
      ++counters_.interrupted;
      continue;
    }
    if (linux_io::is_device_gone(e)) return lost_device();
    if (e != EAGAIN && e != EWOULDBLOCK) {
      ++counters_.io_errors;
      return Status::kIoError;
    }
    const Status w = wait(POLLOUT, deadline_us);
    if (w == Status::kTimeout) {
      ++counters_.write_timeouts;
      return Status::kTimeout;
    }
    if (w != Status::kOk) return w;
  }
  return done;
}

Status TermiosSerialPort::flush_impl() {
  if (tcflush(fd_, TCIOFLUSH) != 0) {
    if (linux_io::is_device_gone(errno)) return lost_device();
    ++counters_.io_errors;
    return Status::kIoError;
  }
  return Status::kOk;
}

void TermiosSerialPort::close_impl() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace hybridloc::hal
