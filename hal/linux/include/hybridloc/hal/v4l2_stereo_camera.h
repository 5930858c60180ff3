// V4l2StereoCamera: a side-by-side UVC stereo camera through V4L2 MMAP streaming (protocols.md §4).
//
// start(): open (O_RDWR | O_NONBLOCK) -> VIDIOC_QUERYCAP (capture + streaming) -> VIDIOC_S_FMT YUYV,
// reading back the size the driver chose -> VIDIOC_REQBUFS kV4l2MaxBuffers MMAP -> VIDIOC_QUERYBUF
// and mmap each -> VIDIOC_QBUF all -> VIDIOC_STREAMON.
// capture(): poll with the timeout -> VIDIOC_DQBUF -> check bytesused -> split the side-by-side YUYV
// frame into left/right gray (Y) -> VIDIOC_QBUF. A short frame (bytesused < sizeimage) or one flagged
// V4L2_BUF_FLAG_ERROR is requeued and counted, and the wait goes on. DQBUF failing with EIO (a
// transient capture error) is counted and every buffer the driver dequeued anyway (neither QUEUED
// nor DONE in VIDIOC_QUERYBUF) is requeued, so repeated EIOs cannot drain the queue. -EINTR from the
// V4l2Io is retried (bounded). Frames are stamped with the Clock at dequeue (see capture()). ENODEV (unplug)
// unmaps, closes and returns kDeviceUnavailable; later captures reopen (at most once per reopen_interval_ms
// on the Clock) and redo format, buffers and mappings. No heap: buffers are the driver's mappings.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/stereo_camera.h"
#include "hybridloc/hal/v4l2_io.h"

namespace hybridloc::hal {

struct V4l2CameraConfig {
  const char* device_path = "/dev/video0";  // copied at construction (at most kCameraPathCapacity - 1 bytes)
  std::uint32_t width_px = 1280;            // requested side-by-side width (both eyes); the driver may adjust
  std::uint32_t height_px = 480;
  std::uint32_t reopen_interval_ms = kCameraDefaultReopenIntervalMs;
};

class V4l2StereoCamera final : public StereoCamera {
 public:
  // `io` and `clock` must outlive the camera. A path too long for kCameraPathCapacity makes
  // start() return kInvalidArgument.
  V4l2StereoCamera(V4l2Io& io, const Clock& clock, const V4l2CameraConfig& config);
  ~V4l2StereoCamera() override;

  // Format read back from the device (valid after a successful start).
  std::uint32_t frame_width_px() const { return width_px_; }  // both eyes
  std::uint32_t frame_height_px() const { return height_px_; }
  std::uint32_t bytes_per_line() const { return bytes_per_line_; }
  std::size_t buffer_count() const { return buffer_count_; }
  bool device_open() const { return fd_ >= 0; }
  // A short English reason for the last failure ("ok" when none).
  const char* last_message() const { return message_; }

 private:
  struct Mapping {
    void* addr = nullptr;
    std::size_t length = 0;
  };

  Status do_start() override;
  Status do_capture(StereoFrameRef& frame, std::uint32_t timeout_ms) override;
  void do_stop() override;

  Status open_device();           // the whole start-up sequence; closes again on failure
  void close_device();            // streamoff, munmap, release buffers, close
  Status lost(const char* what);  // ENODEV: close and report the unplug
  Status fail(Status s, const char* what);
  Status requeue(std::uint32_t index);
  Status requeue_dequeued();  // after a DQBUF error: QBUF every buffer neither queued nor done

  V4l2Io& io_;
  const Clock& clock_;
  char path_[kCameraPathCapacity] = {};
  bool path_ok_ = false;
  std::uint32_t requested_width_px_;
  std::uint32_t requested_height_px_;
  std::uint32_t reopen_interval_ms_;
  int fd_ = -1;
  bool unplugged_ = false;  // lost after a successful start: capture() reopens
  std::uint64_t last_open_attempt_us_ = 0;
  std::uint32_t width_px_ = 0;
  std::uint32_t height_px_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t size_image_ = 0;
  std::size_t buffer_count_ = 0;
  Mapping buffers_[kV4l2MaxBuffers];
  const char* message_ = "ok";
};

}  // namespace hybridloc::hal
