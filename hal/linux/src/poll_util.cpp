#include "poll_util.h"

#include <errno.h>
#include <poll.h>

#include <climits>

#include "hybridloc/hal/clock.h"

namespace hybridloc::hal::linux_io {

int poll_one(int fd, short events, int timeout_ms, short* revents, std::uint32_t* interrupted) {
  const MonotonicClock clock;
  const std::uint64_t deadline_us =
      clock.now_us() + static_cast<std::uint64_t>(timeout_ms < 0 ? 0 : timeout_ms) * 1000u;
  int wait_ms = timeout_ms < 0 ? 0 : timeout_ms;
  for (;;) {
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, wait_ms);
    if (r > 0) {
      if (revents != nullptr) *revents = p.revents;
      return 1;
    }
    if (r == 0) return 0;
    if (errno != EINTR) return -errno;
    if (interrupted != nullptr) ++*interrupted;
    wait_ms = remaining_ms(clock.now_us(), deadline_us);  // interrupted: wait for what is left
  }
}

bool is_device_gone(int err) {
  return err == EIO || err == ENODEV || err == ENXIO || err == ENETDOWN;
}

}  // namespace hybridloc::hal::linux_io
