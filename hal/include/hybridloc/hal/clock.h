// Time for drivers and device state machines. Drivers never read the OS clock
// directly: they ask a Clock, so the simulator can own time (a stepped clock
// makes end-to-end tests deterministic and faster than real time).
#pragma once

#include <cstdint>

namespace hybridloc::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic microseconds since an arbitrary origin.
  virtual std::uint64_t now_us() const = 0;
};

// A clock that moves only when told to: tests and the simulator.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::uint64_t start_us = 0) : now_us_(start_us) {}
  std::uint64_t now_us() const override { return now_us_; }
  void advance_us(std::uint64_t us) { now_us_ += us; }
  void set_us(std::uint64_t us) { now_us_ = us; }

 private:
  std::uint64_t now_us_;
};

// CLOCK_MONOTONIC (hal/linux/src/monotonic_clock.cpp; hybridloc_hal_linux).
class MonotonicClock final : public Clock {
 public:
  std::uint64_t now_us() const override;
};

}  // namespace hybridloc::hal
