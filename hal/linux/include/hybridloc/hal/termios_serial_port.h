// TermiosSerialPort: a SerialPort on a Linux tty (a UART, a USB-serial adapter or a pty slave) through
// termios: raw mode (cfmakeraw), 8N1, no flow control, O_NONBLOCK with poll() timeouts. EINTR retries
// the interrupted system call with the remaining time (poll_util.h). Any timeout is honoured: poll()
// waits are clamped to INT_MAX ms and repeated until the deadline. A hang-up, EIO, ENODEV or ENXIO (the
// adapter was unplugged, the pty master closed) closes the descriptor and gives kDeviceUnavailable; open()
// again to reconnect.
#pragma once

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/serial_port.h"

namespace hybridloc::hal {

class TermiosSerialPort final : public SerialPort {
 public:
  TermiosSerialPort() = default;
  ~TermiosSerialPort() override;
  TermiosSerialPort(const TermiosSerialPort&) = delete;
  TermiosSerialPort& operator=(const TermiosSerialPort&) = delete;

  int fd() const { return fd_; }

 private:
  Status open_impl(const char* path, std::uint32_t baud) override;
  Status set_baud_impl(std::uint32_t baud) override;
  Result<std::size_t> write_impl(Span<const std::uint8_t> bytes, std::uint32_t timeout_ms) override;
  Result<std::size_t> read_impl(Span<std::uint8_t> buffer, std::uint32_t timeout_ms) override;
  Status flush_impl() override;
  void close_impl() override;
  bool is_open_impl() const override { return fd_ >= 0; }

  // Waits for `events` on fd_ until deadline_us (clock_, CLOCK_MONOTONIC): kOk when ready, kTimeout,
  // kDeviceUnavailable on a hang-up or error condition. Each poll() timeout is clamped to INT_MAX ms.
  Status wait(short events, std::uint64_t deadline_us);
  Status lost_device();  // counts, closes, returns kDeviceUnavailable

  MonotonicClock clock_;
  int fd_ = -1;
};

}  // namespace hybridloc::hal
