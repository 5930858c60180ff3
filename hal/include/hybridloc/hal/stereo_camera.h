// StereoCamera: a side-by-side stereo camera that captures into caller-owned frames.
//
// start() opens the device and starts streaming; capture() waits at most `timeout_ms` for the
// next frame and writes it into `frame` (left and right 8-bit gray, stamp_us, sequence);
// stop() releases the device. Errors are values plus the counters:
//   kTimeout            no frame within the timeout (or a recording has no more frames)
//   kDeviceUnavailable  the device is unplugged or cannot be opened; the next capture() retries
//   kBufferTooSmall     `frame` cannot hold the camera's eye size
//   kProtocolError      the device delivers frames that cannot be used (only short frames)
//   kParseError         a recorded file is malformed (see the implementation's last_message())
// Frame sequence numbers grow by one for every delivered frame, across reopen after an unplug.
#pragma once

#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/image.h"

namespace hybridloc::hal {

struct CameraCounters {
  std::uint32_t frames = 0;         // frames delivered to the caller
  std::uint32_t short_frames = 0;   // dropped and requeued: bytesused short, or flagged in error
  std::uint32_t timeouts = 0;       // captures that ended in kTimeout
  std::uint32_t unplugs = 0;        // device loss detected (ENODEV, missing files)
  std::uint32_t reopens = 0;        // successful reopen after a loss
  std::uint32_t open_failures = 0;  // start or reopen attempts that failed
  std::uint32_t io_errors = 0;      // other failed system calls
  std::uint32_t parse_errors = 0;   // malformed recorded files
  Status last_error = Status::kOk;

  Status note(Status s) {
    if (s != Status::kOk) last_error = s;
    return s;
  }
};

class StereoCamera {
 public:
  virtual ~StereoCamera() = default;

  Status start() {
    if (started_) return Status::kOk;
    const Status s = counters_.note(do_start());
    started_ = s == Status::kOk;
    return s;
  }

  // kInvalidArgument before start() or for a timeout over kCameraMaxTimeoutMs.
  Status capture(StereoFrameRef& frame, std::uint32_t timeout_ms) {
    if (!started_ || timeout_ms > kCameraMaxTimeoutMs) return Status::kInvalidArgument;
    const Status s = counters_.note(do_capture(frame, timeout_ms));
    if (s == Status::kOk) {
      frame.sequence = counters_.frames++;
    } else if (s == Status::kTimeout) {
      ++counters_.timeouts;
    }
    return s;
  }

  void stop() {
    if (started_) do_stop();
    started_ = false;
  }

  bool started() const { return started_; }
  const CameraCounters& counters() const { return counters_; }

 protected:
  CameraCounters& mutable_counters() { return counters_; }

 private:
  virtual Status do_start() = 0;
  // Fills frame pixels and stamp_us; the base class numbers the frame.
  virtual Status do_capture(StereoFrameRef& frame, std::uint32_t timeout_ms) = 0;
  virtual void do_stop() = 0;

  CameraCounters counters_;
  bool started_ = false;
};

}  // namespace hybridloc::hal
