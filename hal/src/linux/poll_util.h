// Shared by the Linux drivers (SocketCAN, termios, V4L2): bounded waits and the
// errno values that mean "the device is gone". Private to hal/src/linux.
#pragma once

#include <cstdint>

namespace hybridloc::hal::linux_io {

// A millisecond timeout for poll(): `ms` clamped to [0, INT_MAX] so a huge
// timeout never wraps into poll's "wait forever" (-1).
int clamp_timeout_ms(std::uint64_t ms);

// Milliseconds from now_us until deadline_us, rounded up, clamped as above; 0 when past.
int remaining_ms(std::uint64_t now_us, std::uint64_t deadline_us);

// poll() one descriptor for `events` for at most timeout_ms (< 0 is treated as 0),
// retrying on EINTR with the time that is left (CLOCK_MONOTONIC). Returns 1 and
// sets *revents when ready, 0 on timeout, or -errno. Each EINTR retry adds 1 to *interrupted
// when given (a driver's counter).
int poll_one(int fd, short events, int timeout_ms, short* revents, std::uint32_t* interrupted = nullptr);

// EIO, ENODEV, ENXIO, ENETDOWN: the device was unplugged or its link went away.
bool is_device_gone(int err);

}  // namespace hybridloc::hal::linux_io
