// TracingCanBus: a CanBus that forwards to another one and writes every frame, both directions, as a
// candump log line `(seconds.micros) IFACE ID#DATA` (the hal candump codec) to a FILE.
#pragma once

#include <cstdio>

#include "hybridloc/hal/can_bus.h"
#include "hybridloc/hal/clock.h"

namespace hybridloc::tools {

class TracingCanBus final : public hal::CanBus {
 public:
  // `epoch_us` is added to the clock to stamp lines (0 with a wall clock).
  TracingCanBus(hal::CanBus& inner, const hal::Clock& clock, std::uint64_t epoch_us, const char* iface,
                std::FILE* log);
  hal::CanBusState state() const override { return inner_.state(); }
  const hal::CanBusCounters& counters() const override { return inner_.counters(); }
  const char* last_message() const override { return inner_.last_message(); }

 private:
  Status do_send(const hal::CanFrame& frame, std::uint32_t timeout_ms) override;
  Status do_receive(hal::CanFrame& out, std::uint32_t timeout_ms) override;
  Status do_set_filters(Span<const hal::CanFilter> filters) override { return inner_.set_filters(filters); }
  Status do_recover() override { return inner_.recover(); }
  void log(const hal::CanFrame& frame);

  hal::CanBus& inner_;
  const hal::Clock& clock_;
  std::uint64_t epoch_us_;
  const char* iface_;
  std::FILE* log_;
};

}  // namespace hybridloc::tools
