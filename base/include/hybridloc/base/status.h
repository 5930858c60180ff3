// Error values shared by every firmware layer (algo, hal, firmware).
// Errors are values: functions return a Status or a Result<T>; nothing throws.
#pragma once

#include <cstdint>

namespace hybridloc {

enum class [[nodiscard]] Status : std::uint8_t{
    kOk = 0,
    kInvalidArgument,     // a caller passed a value outside the documented range
    kEmptyInput,          // a scan, a feature set or a map part had no elements
    kNonFiniteInput,      // NaN or infinity in an input
    kCapacityExceeded,    // a fixed-capacity buffer would overflow
    kNoNodes,             // the map has no nodes
    kMapNotFinalized,     // the map was used before Map::finalize()
    kTooFewPoints,        // fewer points than the computation needs
    kDegenerateGeometry,  // points collinear or coincident
    kNoCandidates,        // recognition found no candidate node
    kNotConverged,        // an iterative method ran out of iterations
    kBufferTooSmall,      // a caller-provided buffer cannot hold the output
    kOutOfRange,          // an index or a value outside its limits
    kTimeout,             // a device did not answer in time
    kCrcError,            // a checksum did not match
    kProtocolError,       // bytes that do not form a valid message
    kDeviceFault,         // a device reported a fault
    kDeviceUnavailable,   // a device is unplugged or cannot be opened
    kIoError,             // an operating-system call failed
    kParseError,          // a text or binary file is malformed
};

// A short English sentence for logs and tool output. Never returns null.
constexpr const char* status_message(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidArgument:
      return "invalid argument";
    case Status::kEmptyInput:
      return "empty input";
    case Status::kNonFiniteInput:
      return "input contains NaN or infinity";
    case Status::kCapacityExceeded:
      return "fixed capacity exceeded";
    case Status::kNoNodes:
      return "map has no nodes";
    case Status::kMapNotFinalized:
      return "map is not finalized";
    case Status::kTooFewPoints:
      return "too few points";
    case Status::kDegenerateGeometry:
      return "degenerate geometry (collinear or coincident points)";
    case Status::kNoCandidates:
      return "no candidate node (no object recognized)";
    case Status::kNotConverged:
      return "did not converge";
    case Status::kBufferTooSmall:
      return "output buffer too small";
    case Status::kOutOfRange:
      return "value out of range";
    case Status::kTimeout:
      return "timeout";
    case Status::kCrcError:
      return "CRC error";
    case Status::kProtocolError:
      return "protocol error";
    case Status::kDeviceFault:
      return "device fault";
    case Status::kDeviceUnavailable:
      return "device unavailable";
    case Status::kIoError:
      return "I/O error";
    case Status::kParseError:
      return "parse error";
  }
  return "unknown status";
}

constexpr bool ok(Status s) {
  return s == Status::kOk;
}

}  // namespace hybridloc

// Early return on error, for functions that return Status.
#define HL_TRY(expr)                                                       \
  do {                                                                     \
    const ::hybridloc::Status hl_try_status_ = (expr);                     \
    if (hl_try_status_ != ::hybridloc::Status::kOk) return hl_try_status_; \
  } while (0)
