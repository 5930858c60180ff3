#include "tracing_can_bus.h"

#include <cstring>

#include "hybridloc/hal/candump.h"

namespace hybridloc::tools {

TracingCanBus::TracingCanBus(hal::CanBus& inner, const hal::Clock& clock, std::uint64_t epoch_us,
                             const char* iface, std::FILE* log)
    : inner_(inner), clock_(clock), epoch_us_(epoch_us), iface_(iface), log_(log) {}

void TracingCanBus::log(const hal::CanFrame& frame) {
  if (log_ == nullptr) return;
  hal::CandumpRecord r;
  r.stamp_us = epoch_us_ + clock_.now_us();
  std::snprintf(r.iface, sizeof r.iface, "%s", iface_);
  r.frame = frame;
  char line[hal::kCandumpLineCapacity];
  if (hal::format_candump_line(r, line).ok()) std::fprintf(log_, "%s\n", line);
}

Status TracingCanBus::do_send(const hal::CanFrame& frame, std::uint32_t timeout_ms) {
  const Status s = inner_.send(frame, timeout_ms);
  if (s == Status::kOk) log(frame);
  return s;
}

Status TracingCanBus::do_receive(hal::CanFrame& out, std::uint32_t timeout_ms) {
  const Status s = inner_.receive(&out, timeout_ms);
  if (s == Status::kOk) log(out);
  return s;
}

}  // namespace hybridloc::tools
