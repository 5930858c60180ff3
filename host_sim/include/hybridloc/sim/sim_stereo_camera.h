// The simulated stereo camera at the V4L2 boundary: SimV4l2Device implements hal::V4l2Io with the
// ioctl semantics of a UVC capture device (QUERYCAP, S_FMT that adjusts the size, REQBUFS, QUERYBUF,
// mmap over its own buffers, QBUF/DQBUF queues, STREAMON/OFF, poll readiness), so the real
// hal::V4l2StereoCamera runs unchanged against it. Faults: short frames, DQBUF failing with EIO
// (optionally after dequeuing a buffer, as the V4L2 spec allows), -EINTR from poll/ioctl, unplug and
// replug. Buffer memory is a pool allocated at construction (room for one set of buffers plus one
// set orphaned by an unplug): after construction no call allocates, so HeapGuard tests can cover
// the driver's reopen path.
// Time is simulated: a frame is produced when the test says so, or (auto_produce) when the driver
// polls with nothing ready; poll never sleeps. Frames come from a SimFrameSource.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/image.h"
#include "hybridloc/hal/recorded_stereo_camera.h"
#include "hybridloc/hal/v4l2_io.h"
#include "hybridloc/hal/v4l2_stereo_camera.h"

namespace hybridloc::sim {

// Pictures for the simulated camera: frame `index` into `left` and `right`, already sized.
class SimFrameSource {
 public:
  virtual ~SimFrameSource() = default;
  virtual Status fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) = 0;
};

// A known pattern: left(x, y) = (x + 2 y + 5 index) mod 256, right = left shifted by 3 px
// (right(x, y) = left(x + 3, y)): tests check pixels exactly.
class PatternFrameSource final : public SimFrameSource {
 public:
  static std::uint8_t left_value(std::uint32_t x_px, std::uint32_t y_px, std::uint32_t index) {
    return static_cast<std::uint8_t>((x_px + 2 * y_px + 5 * index) & 0xFF);
  }
  static std::uint8_t right_value(std::uint32_t x_px, std::uint32_t y_px, std::uint32_t index) {
    return left_value(x_px + 3, y_px, index);
  }
  Status fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) override;
};

// Frames of a recorded-files camera (hal::RecordedStereoCamera, started by this source's
// constructor); their size must be the device's eye size. A failed read fills nothing and
// returns the recorder's status (the device then marks the buffer as an error frame).
class RecordedFrameSource final : public SimFrameSource {
 public:
  explicit RecordedFrameSource(const hal::RecordedCameraConfig& config);
  Status fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) override;
  const hal::RecordedStereoCamera& recorder() const { return *recorder_; }
  Status start_status() const { return start_status_; }

 private:
  hal::ManualClock clock_;
  std::unique_ptr<hal::RecordedStereoCamera> recorder_;
  std::unique_ptr<hal::StereoFrame<hal::kCameraMaxEyeWidthPx, hal::kCameraMaxEyeHeightPx>> frame_;
  Status start_status_ = Status::kOk;
};

struct SimV4l2Config {
  std::string path = "/dev/video-sim";
  std::uint32_t width_px = 64;  // native side-by-side width (both eyes, even); S_FMT always gives this size
  std::uint32_t height_px = 24;
  std::uint32_t line_padding_bytes = 0;   // bytesperline = 2 * width + padding
  std::uint32_t max_buffers = 4;          // REQBUFS grants at most this many
  bool auto_produce = true;               // poll with nothing ready produces a frame
  std::uint64_t frame_period_us = 33333;  // timestamps of produced frames
};

class SimV4l2Device final : public hal::V4l2Io {
 public:
  SimV4l2Device(const SimV4l2Config& config, SimFrameSource& source);

  // Device side (the test or the simulator).
  bool produce_frame();  // fills the oldest queued buffer; false if none or not streaming
  void inject_short_frames(std::uint32_t count) { short_frames_pending_ += count; }
  // The next `count` DQBUFs with a frame ready fail with -EIO; with `dequeue` the frame's buffer
  // is dequeued anyway (left with the application, neither QUEUED nor DONE).
  void inject_dqbuf_eio(std::uint32_t count, bool dequeue) {
    dqbuf_eio_pending_ += count;
    dqbuf_eio_dequeues_ = dequeue;
  }
  // The next `count` poll() calls, then the next `count` ioctl() calls, return -EINTR.
  void inject_eintr(std::uint32_t polls, std::uint32_t ioctls) {
    eintr_polls_pending_ += polls;
    eintr_ioctls_pending_ += ioctls;
  }
  void unplug();  // open descriptors answer ENODEV; open() fails with ENOENT
  void replug();  // open() works again (descriptors from before stay dead)
  void set_auto_produce(bool on) { config_.auto_produce = on; }

  // Observation.
  bool streaming() const { return streaming_; }
  std::size_t open_descriptors() const;
  std::size_t live_mappings() const;  // including buffers of the device before an unplug
  std::uint32_t frames_produced() const { return produced_; }
  std::uint32_t short_frames_produced() const { return short_produced_; }
  std::size_t buffer_count() const { return buffers_.size(); }
  std::size_t queued_buffers() const;  // QUEUED or DONE: the driver's side of the queue
  int last_poll_timeout_ms() const { return last_poll_timeout_ms_; }

  // hal::V4l2Io.
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  int mmap(int fd, std::size_t length, off_t offset, void** addr) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(int fd, short events, int timeout_ms, short* revents) override;

 private:
  enum class BufState { kUser, kQueued, kDone };
  struct Buffer {
    std::uint8_t* data = nullptr;  // a slot of pool_
    std::size_t size = 0;
    int slot = -1;
    BufState state = BufState::kUser;
    std::uint64_t ticket = 0;
    std::uint32_t bytesused = 0;
    std::uint32_t sequence = 0;
    std::uint64_t stamp_us = 0;
    int mappings = 0;
  };
  struct Descriptor {
    int fd = -1;
    std::uint32_t generation = 0;
  };

  int check_fd(int fd) const;  // 0, -EBADF or -ENODEV
  int oldest(BufState state) const;
  std::uint32_t bytes_per_line() const { return 2 * config_.width_px + config_.line_padding_bytes; }
  std::uint32_t size_image() const { return bytes_per_line() * config_.height_px; }
  void stream_off();
  void release(Buffer& b);  // frees its pool slot

  SimV4l2Config config_;
  SimFrameSource& source_;
  std::vector<std::uint8_t> left_storage_;
  std::vector<std::uint8_t> right_storage_;
  hal::GrayImageRef left_;
  hal::GrayImageRef right_;
  std::vector<std::uint8_t> pool_;  // 2 * max_buffers slots of size_image() bytes
  std::vector<bool> slot_used_;
  std::vector<Buffer> buffers_;
  std::vector<Buffer> orphans_;  // buffers of an unplugged device, still mapped
  std::vector<Descriptor> descriptors_;
  bool plugged_ = true;
  bool streaming_ = false;
  bool format_set_ = false;
  std::uint32_t generation_ = 0;
  int next_fd_ = 100;
  std::uint64_t next_ticket_ = 1;
  std::uint32_t produced_ = 0;
  std::uint32_t short_produced_ = 0;
  std::uint32_t short_frames_pending_ = 0;
  std::uint32_t stream_sequence_ = 0;
  int last_poll_timeout_ms_ = -1;
  std::uint32_t dqbuf_eio_pending_ = 0;
  bool dqbuf_eio_dequeues_ = false;
  std::uint32_t eintr_polls_pending_ = 0;
  std::uint32_t eintr_ioctls_pending_ = 0;
};

// The simulated camera as a whole: the device, a clock and the real driver over it.
class SimStereoCamera {
 public:
  SimStereoCamera(const SimV4l2Config& config, SimFrameSource& source);
  SimV4l2Device& device() { return device_; }
  hal::V4l2StereoCamera& camera() { return camera_; }
  hal::ManualClock& clock() { return clock_; }

 private:
  SimV4l2Device device_;
  hal::ManualClock clock_;
  hal::V4l2StereoCamera camera_;
};

}  // namespace hybridloc::sim
