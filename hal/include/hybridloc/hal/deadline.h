// Deadlines in milliseconds for bounded waits: pure arithmetic shared by the device logic (the
// LMS2xx driver's event loop) and the Linux drivers' poll() calls.
#pragma once

#include <climits>
#include <cstdint>

namespace hybridloc::hal {

// A millisecond timeout for poll(): `ms` clamped to [0, INT_MAX] so a huge timeout never wraps
// into poll's "wait forever" (-1).
inline int clamp_timeout_ms(std::uint64_t ms) {
  return ms > static_cast<std::uint64_t>(INT_MAX) ? INT_MAX : static_cast<int>(ms);
}

// Milliseconds from now_us until deadline_us, rounded up, clamped as above; 0 when past.
inline int remaining_ms(std::uint64_t now_us, std::uint64_t deadline_us) {
  if (now_us >= deadline_us) return 0;
  const std::uint64_t left_us = deadline_us - now_us;
  return clamp_timeout_ms(left_us / 1000u + (left_us % 1000u != 0 ? 1u : 0u));  // no overflow near 2^64
}

}  // namespace hybridloc::hal
