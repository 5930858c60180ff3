// Shared by the Linux drivers (SocketCAN, termios, V4L2): bounded waits and the
// errno values that mean "the device is gone". Private to hal/linux/src.
#pragma once

#include <cstdint>

#include "hybridloc/hal/deadline.h"

namespace hybridloc::hal::linux_io {

// The deadline arithmetic is pure (hal/deadline.h); the drivers here name it as before.
using ::hybridloc::hal::clamp_timeout_ms;
using ::hybridloc::hal::remaining_ms;

// poll() one descriptor for `events` for at most timeout_ms (< 0 is treated as 0),
// retrying on EINTR with the time that is left (CLOCK_MONOTONIC). Returns 1 and
// sets *revents when ready, 0 on timeout, or -errno. Each EINTR retry adds 1 to *interrupted
// when given (a driver's counter).
int poll_one(int fd, short events, int timeout_ms, short* revents, std::uint32_t* interrupted = nullptr);

// EIO, ENODEV, ENXIO, ENETDOWN: the device was unplugged or its link went away.
bool is_device_gone(int err);

}  // namespace hybridloc::hal::linux_io
