// V4l2StereoCamera: V4L2 MMAP streaming of a side-by-side YUYV stereo frame (protocols.md §4).
#include "hybridloc/hal/v4l2_stereo_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cstring>

#include "poll_util.h"

namespace hybridloc::hal {
namespace {

constexpr std::size_t kMaxSpuriousWakeups = 2;  // poll ready but DQBUF says EAGAIN
constexpr std::size_t kMaxInterrupts = 8;       // -EINTR from a (simulated) V4l2Io, retried

// The device is gone (r is a V4l2Io result, -errno). EIO is not: for V4L2 it is a transient capture
// error (signal loss, a corrupt transfer) and the stream goes on (V4L2 spec, VIDIOC_DQBUF).
bool lost_errno(int r) {
  return r < 0 && r != -EIO && linux_io::is_device_gone(-r);
}

}  // namespace

V4l2StereoCamera::V4l2StereoCamera(V4l2Io& io, const Clock& clock, const V4l2CameraConfig& config)
    : io_(io),
      clock_(clock),
      requested_width_px_(config.width_px),
      requested_height_px_(config.height_px),
      reopen_interval_ms_(config.reopen_interval_ms) {
  if (config.device_path != nullptr) {
    const std::size_t n = std::strlen(config.device_path);
    if (n > 0 && n < kCameraPathCapacity) {
      std::memcpy(path_, config.device_path, n + 1);
      path_ok_ = true;
    }
  }
}

V4l2StereoCamera::~V4l2StereoCamera() {
  close_device();
}

Status V4l2StereoCamera::fail(Status s, const char* what) {
  message_ = what;
  if (s == Status::kIoError) ++mutable_counters().io_errors;
  close_device();
  return s;
}

Status V4l2StereoCamera::lost(const char* what) {
  message_ = what;
  close_device();
  unplugged_ = true;
  ++mutable_counters().unplugs;
  return Status::kDeviceUnavailable;
}

Status V4l2StereoCamera::do_start() {
  if (!path_ok_) {
    message_ = "device path empty or too long";
    return Status::kInvalidArgument;
  }
  if (requested_width_px_ == 0 || requested_height_px_ == 0) {
    message_ = "requested size is zero";
    return Status::kInvalidArgument;
  }
  const Status s = open_device();
  if (s != Status::kOk) ++mutable_counters().open_failures;
  return s;
}

void V4l2StereoCamera::do_stop() {
  close_device();
  unplugged_ = false;
}

Status V4l2StereoCamera::open_device() {
  last_open_attempt_us_ = clock_.now_us();
  const int fd = io_.open(path_, O_RDWR | O_NONBLOCK);
  if (fd < 0) {
    message_ = fd == -EACCES ? "cannot open the video device: permission denied"
                             : "cannot open the video device (missing or unplugged)";
    return Status::kDeviceUnavailable;
  }
  fd_ = fd;

  v4l2_capability cap;
  std::memset(&cap, 0, sizeof(cap));
  int r = io_.ioctl(fd_, VIDIOC_QUERYCAP, &cap);
  if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during VIDIOC_QUERYCAP");
  if (r < 0) return fail(Status::kProtocolError, "VIDIOC_QUERYCAP failed: not a V4L2 device");
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    return fail(Status::kProtocolError, "device cannot capture video with streaming I/O");
  }

  v4l2_format fmt;
  std::memset(&fmt, 0, sizeof(fmt));
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = requested_width_px_;
  fmt.fmt.pix.height = requested_height_px_;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  r = io_.ioctl(fd_, VIDIOC_S_FMT, &fmt);
  if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during VIDIOC_S_FMT");
  if (r < 0) return fail(Status::kIoError, "VIDIOC_S_FMT failed");
  // The driver may have changed the size: use what it read back.
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.pixelformat != V4L2_PIX_FMT_YUYV) return fail(Status::kProtocolError, "device does not offer YUYV");
  if (pix.width == 0 || pix.height == 0 || pix.width % 2 != 0) {
    return fail(Status::kProtocolError, "device reports an unusable frame size");
  }
  if (pix.width / 2 > kCameraMaxEyeWidthPx || pix.height > kCameraMaxEyeHeightPx) {
    return fail(Status::kCapacityExceeded, "device frame larger than the camera capacity");
  }
  width_px_ = pix.width;
  height_px_ = pix.height;
  bytes_per_line_ = pix.bytesperline >= 2 * pix.width ? pix.bytesperline : 2 * pix.width;
  size_image_ = bytes_per_line_ * height_px_;

  v4l2_requestbuffers req;
  std::memset(&req, 0, sizeof(req));
  req.count = kV4l2MaxBuffers;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  r = io_.ioctl(fd_, VIDIOC_REQBUFS, &req);
  if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during VIDIOC_REQBUFS");
  if (r < 0) return fail(Status::kIoError, "VIDIOC_REQBUFS (MMAP) failed");
  if (req.count < kV4l2MinBuffers) return fail(Status::kProtocolError, "device granted too few buffers");
  const std::size_t count = req.count < kV4l2MaxBuffers ? req.count : kV4l2MaxBuffers;

  for (std::size_t i = 0; i < count; ++i) {
    v4l2_buffer buf;
    std::memset(&buf, 0, sizeof(buf));
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(i);
    r = io_.ioctl(fd_, VIDIOC_QUERYBUF, &buf);
    if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during VIDIOC_QUERYBUF");
    if (r < 0) return fail(Status::kIoError, "VIDIOC_QUERYBUF failed");
    if (buf.length < size_image_) return fail(Status::kProtocolError, "device buffer smaller than a frame");
    void* addr = nullptr;
    r = io_.mmap(fd_, buf.length, static_cast<off_t>(buf.m.offset), &addr);
    if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during mmap");
    if (r < 0) return fail(Status::kIoError, "mmap of a capture buffer failed");
    buffers_[i].addr = addr;
    buffers_[i].length = buf.length;
    buffer_count_ = i + 1;
  }
  for (std::size_t i = 0; i < buffer_count_; ++i) {
    const Status s = requeue(static_cast<std::uint32_t>(i));
    if (s != Status::kOk) return fail(s, "VIDIOC_QBUF failed");
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  r = io_.ioctl(fd_, VIDIOC_STREAMON, &type);
  if (lost_errno(r)) return fail(Status::kDeviceUnavailable, "device vanished during VIDIOC_STREAMON");
  if (r < 0) return fail(Status::kIoError, "VIDIOC_STREAMON failed");
  message_ = "ok";
  return Status::kOk;
}

Status V4l2StereoCamera::requeue(std::uint32_t index) {
  v4l2_buffer buf;
  std::memset(&buf, 0, sizeof(buf));
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = index;
  const int r = io_.ioctl(fd_, VIDIOC_QBUF, &buf);
  if (lost_errno(r)) return Status::kDeviceUnavailable;
  return r < 0 ? Status::kIoError : Status::kOk;
}

Status V4l2StereoCamera::requeue_dequeued() {
  // No buffer is held between captures, so one that is neither queued nor done is the driver's.
  for (std::size_t i = 0; i < buffer_count_; ++i) {
    v4l2_buffer buf;
    std::memset(&buf, 0, sizeof(buf));
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(i);
    const int r = io_.ioctl(fd_, VIDIOC_QUERYBUF, &buf);
    if (lost_errno(r)) return Status::kDeviceUnavailable;
    if (r < 0) return Status::kIoError;
    if ((buf.flags & (V4L2_BUF_FLAG_QUEUED | V4L2_BUF_FLAG_DONE)) != 0) continue;
    const Status s = requeue(static_cast<std::uint32_t>(i));
    if (s != Status::kOk) return s;
  }
  return Status::kOk;
}

void V4l2StereoCamera::close_device() {
  if (fd_ < 0) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  (void)io_.ioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails with ENODEV after an unplug: nothing to do
  for (std::size_t i = 0; i < buffer_count_; ++i) {
    if (buffers_[i].addr != nullptr) (void)io_.munmap(buffers_[i].addr, buffers_[i].length);
    buffers_[i] = Mapping{};
  }
  buffer_count_ = 0;
  v4l2_requestbuffers req;
  std::memset(&req, 0, sizeof(req));
  req.count = 0;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  (void)io_.ioctl(fd_, VIDIOC_REQBUFS, &req);
  (void)io_.close(fd_);
  fd_ = -1;
}

Status V4l2StereoCamera::do_capture(StereoFrameRef& frame, std::uint32_t timeout_ms) {
  if (fd_ < 0) {
    const std::uint64_t now_us = clock_.now_us();
    if (now_us - last_open_attempt_us_ < static_cast<std::uint64_t>(reopen_interval_ms_) * 1000) {
      message_ = "device unplugged: waiting before the next reopen";
      return Status::kDeviceUnavailable;
    }
    const Status s = open_device();
    if (s != Status::kOk) {
      ++mutable_counters().open_failures;
      return s;
    }
    if (unplugged_) ++mutable_counters().reopens;
    unplugged_ = false;
  }

  const std::uint64_t deadline_us = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000;
  std::size_t spurious = 0;
  std::size_t dropped = 0;
  std::size_t interrupts = 0;
  while (dropped <= kCameraMaxDropsPerCapture && spurious <= kMaxSpuriousWakeups &&
         interrupts <= kMaxInterrupts) {
    short revents = 0;
    int r = io_.poll(fd_, POLLIN, linux_io::remaining_ms(clock_.now_us(), deadline_us), &revents);
    if (r == -EINTR) {  // poll again with the time that is left
      ++interrupts;
      continue;
    }
    if (lost_errno(r)) return lost("device unplugged (poll)");
    if (r < 0) {
      ++mutable_counters().io_errors;
      message_ = "poll failed";
      return Status::kIoError;
    }
    if (r == 0) {
      message_ = "no frame within the timeout";
      return Status::kTimeout;
    }

    v4l2_buffer buf;
    std::memset(&buf, 0, sizeof(buf));
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    r = io_.ioctl(fd_, VIDIOC_DQBUF, &buf);
    if (r == -EINTR) {
      ++interrupts;
      continue;
    }
    if (r == -EAGAIN) {
      // Readable without a frame: an error condition if poll said so, else a spurious wake-up.
      if ((revents & (POLLERR | POLLHUP)) != 0) return lost("device reports an error: reopening");
      ++spurious;
      continue;
    }
    if (lost_errno(r)) return lost("device unplugged (VIDIOC_DQBUF)");
    if (r == -EIO) {  // a transient capture error: the next buffer may be fine
      ++mutable_counters().io_errors;
      ++dropped;
      // The driver may have dequeued a buffer despite the error: give it back, or repeated EIOs
      // would drain the queue and the stream would stall.
      const Status q = requeue_dequeued();
      if (q == Status::kDeviceUnavailable) return lost("device unplugged (VIDIOC_QBUF)");
      if (q != Status::kOk) return fail(q, "VIDIOC_QBUF failed");
      continue;
    }
    if (r < 0) {
      ++mutable_counters().io_errors;
      message_ = "VIDIOC_DQBUF failed";
      return Status::kIoError;
    }
    if (buf.index >= buffer_count_) {
      message_ = "VIDIOC_DQBUF returned an unknown buffer index";
      return Status::kProtocolError;
    }
    const Mapping& m = buffers_[buf.index];
    const std::size_t used = buf.bytesused < m.length ? buf.bytesused : m.length;
    if ((buf.flags & V4L2_BUF_FLAG_ERROR) != 0 || used < size_image_) {
      ++mutable_counters().short_frames;
      ++dropped;
      const Status q = requeue(buf.index);
      if (q == Status::kDeviceUnavailable) return lost("device unplugged (VIDIOC_QBUF)");
      if (q != Status::kOk) return fail(q, "VIDIOC_QBUF failed");
      continue;
    }
    const Status s =
        split_side_by_side_yuyv(Span<const std::uint8_t>(static_cast<const std::uint8_t*>(m.addr), used),
                                width_px_, height_px_, bytes_per_line_, frame);
    // Stamped with the driver's Clock at dequeue, not buf.timestamp: the buffer time stamp is
    // CLOCK_MONOTONIC-based (a different time base from a simulated or stepped Clock) and some UVC
    // devices leave it empty (no V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC); the dequeue is at most a
    // frame period after the exposure.
    frame.stamp_us = clock_.now_us();
    const Status q = requeue(buf.index);
    if (q == Status::kDeviceUnavailable) {
      (void)lost("device unplugged (VIDIOC_QBUF)");  // the frame is intact: deliver it
    } else if (q != Status::kOk) {
      (void)fail(q, "VIDIOC_QBUF failed");  // reopened on the next capture
      unplugged_ = true;
    }
    if (s != Status::kOk) message_ = "frame does not fit the caller's frame";
    return s;
  }
  if (interrupts > kMaxInterrupts) {
    message_ = "interrupted (EINTR) too often";
    ++mutable_counters().io_errors;
    return Status::kIoError;
  }
  message_ = "only unusable (short or corrupt) frames arrived";
  return Status::kProtocolError;
}

}  // namespace hybridloc::hal
