// SerialPort: a byte stream to one device on a serial line (RS-232/422, USB-serial, a pty in tests).
// Public methods check their arguments once; implementations override the private virtuals.
// Every wait has a timeout; nothing blocks forever. Implementation: TermiosSerialPort.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::hal {

inline constexpr std::size_t kSerialPathCapacity = 128;  // bytes incl. the terminating zero

// The line speeds the drivers use: 9600, 19200, 38400 and 500000 baud.
constexpr bool serial_baud_supported(std::uint32_t baud) {
  return baud == 9600 || baud == 19200 || baud == 38400 || baud == 500000;
}

struct SerialCounters {
  std::uint32_t opens = 0;          // successful open() calls
  std::uint32_t open_failures = 0;  // open() calls that failed
  std::uint64_t bytes_read = 0;
  std::uint64_t bytes_written = 0;
  std::uint32_t read_timeouts = 0;   // read() calls that ended without a byte
  std::uint32_t write_timeouts = 0;  // write() calls that could not finish in time
  std::uint32_t interrupted = 0;     // system calls retried after EINTR
  std::uint32_t disconnects = 0;     // hang-ups / EIO / ENODEV seen (unplug)
  std::uint32_t io_errors = 0;       // other failed system calls
};

class SerialPort {
 public:
  virtual ~SerialPort() = default;

  // Opens `path` at `baud`, raw 8N1. Closes a port that is already open first. kInvalidArgument for a
  // null, empty or too long path or an unsupported baud; kDeviceUnavailable when the device is missing.
  Status open(const char* path, std::uint32_t baud);
  // kInvalidArgument for an unsupported baud, kDeviceUnavailable when not open.
  Status set_baud(std::uint32_t baud);
  // Writes all of `bytes` within timeout_ms: the count, or kTimeout (part may have been written),
  // kDeviceUnavailable after an unplug (close() and open() again).
  Result<std::size_t> write(Span<const std::uint8_t> bytes, std::uint32_t timeout_ms);
  // Waits up to timeout_ms for at least one byte and returns what is there (up to buffer.size()):
  // the count, kTimeout when nothing came, kDeviceUnavailable after an unplug, kInvalidArgument
  // for an empty buffer.
  Result<std::size_t> read(Span<std::uint8_t> buffer, std::uint32_t timeout_ms);
  // Discards unread input and unsent output.
  Status flush();
  void close();

  bool is_open() const { return is_open_impl(); }
  std::uint32_t baud() const { return baud_; }
  const SerialCounters& counters() const { return counters_; }

 protected:
  SerialCounters counters_;

 private:
  virtual Status open_impl(const char* path, std::uint32_t baud) = 0;
  virtual Status set_baud_impl(std::uint32_t baud) = 0;
  virtual Result<std::size_t> write_impl(Span<const std::uint8_t> bytes, std::uint32_t timeout_ms) = 0;
  virtual Result<std::size_t> read_impl(Span<std::uint8_t> buffer, std::uint32_t timeout_ms) = 0;
  virtual Status flush_impl() = 0;
  virtual void close_impl() = 0;
  virtual bool is_open_impl() const = 0;

  std::uint32_t baud_ = 0;
};

inline Status SerialPort::open(const char* path, std::uint32_t baud) {
  std::size_t n = 0;
  while (path != nullptr && n < kSerialPathCapacity && path[n] != '\0') ++n;
  if (path == nullptr || n == 0 || n >= kSerialPathCapacity || !serial_baud_supported(baud)) {
    ++counters_.open_failures;
    return Status::kInvalidArgument;
  }
  if (is_open()) close();
  const Status s = open_impl(path, baud);
  if (s != Status::kOk) {
    ++counters_.open_failures;
    return s;
  }
  ++counters_.opens;
  baud_ = baud;
  return Status::kOk;
}

inline Status SerialPort::set_baud(std::uint32_t baud) {
  if (!serial_baud_supported(baud)) return Status::kInvalidArgument;
  if (!is_open()) return Status::kDeviceUnavailable;
  HL_TRY(set_baud_impl(baud));
  baud_ = baud;
  return Status::kOk;
}

inline Result<std::size_t> SerialPort::write(Span<const std::uint8_t> bytes, std::uint32_t timeout_ms) {
  if (!is_open()) return Status::kDeviceUnavailable;
  if (bytes.empty()) return std::size_t{0};
  return write_impl(bytes, timeout_ms);
}

inline Result<std::size_t> SerialPort::read(Span<std::uint8_t> buffer, std::uint32_t timeout_ms) {
  if (buffer.empty()) return Status::kInvalidArgument;
  if (!is_open()) return Status::kDeviceUnavailable;
  return read_impl(buffer, timeout_ms);
}

inline Status SerialPort::flush() {
  if (!is_open()) return Status::kDeviceUnavailable;
  return flush_impl();
}

inline void SerialPort::close() {
  if (is_open()) close_impl();
}

}  // namespace hybridloc::hal
