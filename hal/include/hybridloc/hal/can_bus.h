// CanBus: a classic CAN 2.0 bus seen from one node (the pan/tilt master). Frames go out with
// send() and come in with receive(); both wait at most `timeout_ms` and never block longer.
//
// Error frames (when enabled, see CanBusConfig::receive_error_frames) are delivered by receive()
// like any other frame (CanFrame::error set) after the bus has decoded them with decode_can_error:
// a bus-off error frame puts the bus in CanBusState::kBusOff, a "restarted" one (or any frame
// received) back to kActive. While bus-off, send() refuses frames with kDeviceUnavailable.
// A device that goes away (unplugged adapter, link down) leaves the bus kClosed. recover() starts
// the way back from either; state() says when the bus is back.
//
// Public methods check their arguments; implementations override the private virtuals.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/can_frame.h"

namespace hybridloc::hal {

inline constexpr std::size_t kCanMaxFilters = 8;  // receive filters per bus

// A frame passes when (frame id & mask) == (filter id & mask), standard and extended alike
// (as CAN_RAW_FILTER does with the flag bits left out of the mask). No filter = everything passes.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

enum class CanBusState : std::uint8_t {
  kClosed,   // not opened, or closed after a failure
  kActive,   // frames flow
  kPassive,  // the controller reported error-passive (frames still flow)
  kBusOff,   // the controller left the bus: recover() is needed
};
inline const char* can_bus_state_name(CanBusState state) {
  switch (state) {
    case CanBusState::kClosed:
      return "closed";
    case CanBusState::kActive:
      return "active";
    case CanBusState::kPassive:
      return "error passive";
    case CanBusState::kBusOff:
      return "bus-off";
  }
  return "unknown";
}

struct CanBusCounters {
  std::uint32_t tx_frames = 0;       // frames written
  std::uint32_t rx_frames = 0;       // frames delivered by receive() (error frames included)
  std::uint32_t tx_enobufs = 0;      // writes refused with ENOBUFS (transmit queue full)
  std::uint32_t tx_timeouts = 0;     // send() gave up at its timeout
  std::uint32_t rx_bad_records = 0;  // reads that were not exactly one valid 16-byte record
  std::uint32_t rx_filtered = 0;     // frames dropped by the receive filters
  std::uint32_t error_frames = 0;    // error frames received
  std::uint32_t bus_off_events = 0;  // transitions into bus-off
  std::uint32_t recoveries = 0;      // returns to active after a bus-off or a lost device
  std::uint32_t device_losses = 0;   // the device went away (unplugged, link down, peer closed)
  std::uint32_t io_errors = 0;       // other failed system calls
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  // kInvalidArgument for a frame that does not validate; kDeviceUnavailable while closed or
  // bus-off; kTimeout when the frame could not be queued within timeout_ms; kIoError.
  Status send(const CanFrame& frame, std::uint32_t timeout_ms);
  // The next frame that passes the filters. kTimeout when none came within timeout_ms (0 = only
  // what is already there); kInvalidArgument for a null `out`; kDeviceUnavailable while closed;
  // kIoError when the other end went away.
  Status receive(CanFrame* out, std::uint32_t timeout_ms);
  // Replaces the receive filters (at most kCanMaxFilters; an empty span passes everything).
  Status set_filters(Span<const CanFilter> filters);
  // Starts bringing a bus-off (or lost) bus back; kOk means under way or done (see state()), an
  // error that it cannot be done now. See the implementation for how.
  Status recover() { return do_recover(); }

  virtual CanBusState state() const = 0;
  virtual const CanBusCounters& counters() const = 0;
  // The last failure in words ("" when none or not known).
  virtual const char* last_message() const { return ""; }

 private:
  virtual Status do_send(const CanFrame& frame, std::uint32_t timeout_ms) = 0;
  virtual Status do_receive(CanFrame& out, std::uint32_t timeout_ms) = 0;
  virtual Status do_set_filters(Span<const CanFilter> filters) = 0;
  virtual Status do_recover() = 0;
};

// True when `frame` passes `filter` (see CanFilter).
inline bool can_filter_matches(const CanFilter& filter, const CanFrame& frame) {
  return (frame.id & filter.mask) == (filter.id & filter.mask);
}

inline Status CanBus::send(const CanFrame& frame, std::uint32_t timeout_ms) {
  if (validate_can_frame(frame) != Status::kOk) return Status::kInvalidArgument;
  return do_send(frame, timeout_ms);
}

inline Status CanBus::receive(CanFrame* out, std::uint32_t timeout_ms) {
  if (out == nullptr) return Status::kInvalidArgument;
  return do_receive(*out, timeout_ms);
}

inline Status CanBus::set_filters(Span<const CanFilter> filters) {
  if (filters.size() > kCanMaxFilters) return Status::kCapacityExceeded;
  return do_set_filters(filters);
}

}  // namespace hybridloc::hal
