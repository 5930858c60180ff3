// SimV4l2Device: the ioctl semantics of a V4L2 MMAP capture device over host memory.
#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cstring>

#include "hybridloc/sim/sim_stereo_camera.h"

namespace hybridloc::sim {
namespace {

constexpr std::uint32_t kOffsetStride = 1u << 20;  // mmap offset of buffer i: i * stride

}  // namespace

SimV4l2Device::SimV4l2Device(const SimV4l2Config& config, SimFrameSource& source)
    : config_(config),
      source_(source),
      left_storage_(static_cast<std::size_t>(config.width_px / 2) * config.height_px),
      right_storage_(left_storage_.size()),
      left_(left_storage_.data(), left_storage_.size()),
      right_(right_storage_.data(), right_storage_.size()) {
  (void)left_.set_size(config.width_px / 2, config.height_px);
  (void)right_.set_size(config.width_px / 2, config.height_px);
  descriptors_.reserve(16);
  // Everything the device will ever need: no allocation after construction.
  const std::size_t slots = 2 * static_cast<std::size_t>(config_.max_buffers);
  pool_.assign(slots * size_image(), 0);
  slot_used_.assign(slots, false);
  buffers_.reserve(config_.max_buffers);
  orphans_.reserve(slots);
}

void SimV4l2Device::release(Buffer& b) {
  if (b.slot >= 0) slot_used_[static_cast<std::size_t>(b.slot)] = false;
  b.slot = -1;
  b.data = nullptr;
  b.size = 0;
}

std::size_t SimV4l2Device::queued_buffers() const {
  std::size_t n = 0;
  for (const Buffer& b : buffers_) n += b.state != BufState::kUser ? 1 : 0;
  return n;
}

std::size_t SimV4l2Device::open_descriptors() const {
  return descriptors_.size();
}

std::size_t SimV4l2Device::live_mappings() const {
  std::size_t n = 0;
  for (const Buffer& b : buffers_) n += static_cast<std::size_t>(b.mappings);
  for (const Buffer& b : orphans_) n += static_cast<std::size_t>(b.mappings);
  return n;
}

void SimV4l2Device::unplug() {
  plugged_ = false;
  ++generation_;
  streaming_ = false;
  format_set_ = false;
  // The kernel device is gone: its buffers live on only while still mapped.
  for (Buffer& b : buffers_) {
    if (b.mappings > 0) {
      orphans_.push_back(b);  // within the reserved capacity: orphans hold at most all slots
    } else {
      release(b);
    }
  }
  buffers_.clear();
}

void SimV4l2Device::replug() {
  plugged_ = true;
}

int SimV4l2Device::check_fd(int fd) const {
  for (const Descriptor& d : descriptors_) {
    if (d.fd == fd) return d.generation == generation_ && plugged_ ? 0 : -ENODEV;
  }
  return -EBADF;
}

int SimV4l2Device::oldest(BufState state) const {
  int best = -1;
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    if (buffers_[i].state == state && (best < 0 || buffers_[i].ticket < buffers_[best].ticket)) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

bool SimV4l2Device::produce_frame() {
  if (!plugged_ || !streaming_) return false;
  const int i = oldest(BufState::kQueued);
  if (i < 0) return false;
  Buffer& b = buffers_[static_cast<std::size_t>(i)];
  const Status s = source_.fill(produced_, left_, right_);
  if (s == Status::kOk) {
    (void)hal::pack_side_by_side_yuyv(left_, right_, bytes_per_line(), Span<std::uint8_t>(b.data, b.size));
  }
  b.bytesused = size_image();
  if (short_frames_pending_ > 0 || s != Status::kOk) {
    if (short_frames_pending_ > 0) --short_frames_pending_;
    b.bytesused = size_image() / 2;
    ++short_produced_;
  }
  b.sequence = stream_sequence_++;
  b.stamp_us = static_cast<std::uint64_t>(produced_) * config_.frame_period_us;
  b.state = BufState::kDone;
  b.ticket = next_ticket_++;
  ++produced_;
  return true;
}

void SimV4l2Device::stream_off() {
  streaming_ = false;
  for (Buffer& b : buffers_) b.state = BufState::kUser;
}

int SimV4l2Device::open(const char* path, int /*flags*/) {
  if (path == nullptr || config_.path != path) return -ENOENT;
  if (!plugged_) return -ENOENT;
  if (descriptors_.size() >= 16) return -EMFILE;
  descriptors_.push_back(Descriptor{next_fd_, generation_});
  return next_fd_++;
}

int SimV4l2Device::close(int fd) {
  for (std::size_t i = 0; i < descriptors_.size(); ++i) {
    if (descriptors_[i].fd == fd) {
      const bool current = descriptors_[i].generation == generation_;
      descriptors_.erase(descriptors_.begin() + static_cast<long>(i));
      // Closing the owner releases the queue; mapped memory stays until munmap (as in the kernel).
      if (current) stream_off();
      return 0;
    }
  }
  return -EBADF;
}

int SimV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  const int c = check_fd(fd);
  if (c != 0) return c;
  if (eintr_ioctls_pending_ > 0) {
    --eintr_ioctls_pending_;
    return -EINTR;
  }
  if (arg == nullptr) return -EFAULT;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof(*cap));
      std::strncpy(reinterpret_cast<char*>(cap->driver), "sim_v4l2", sizeof(cap->driver) - 1);
      std::strncpy(reinterpret_cast<char*>(cap->card), "Simulated side-by-side stereo",
                   sizeof(cap->card) - 1);
      cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_S_FMT:
    case VIDIOC_G_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return -EINVAL;
      if (request == VIDIOC_S_FMT && (streaming_ || !buffers_.empty())) return -EBUSY;
      // A fixed-mode camera: whatever was asked, the native size in YUYV.
      v4l2_pix_format& pix = fmt->fmt.pix;
      pix.width = config_.width_px;
      pix.height = config_.height_px;
      pix.pixelformat = V4L2_PIX_FMT_YUYV;
      pix.field = V4L2_FIELD_NONE;
      pix.bytesperline = bytes_per_line();
      pix.sizeimage = size_image();
      pix.colorspace = V4L2_COLORSPACE_SRGB;
      if (request == VIDIOC_S_FMT) format_set_ = true;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* req = static_cast<v4l2_requestbuffers*>(arg);
      if (req->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req->memory != V4L2_MEMORY_MMAP) return -EINVAL;
      if (streaming_ && req->count > 0) return -EBUSY;
      for (const Buffer& b : buffers_) {
        if (b.mappings > 0) return -EBUSY;
      }
      stream_off();
      const std::uint32_t n = req->count < config_.max_buffers ? req->count : config_.max_buffers;
      for (Buffer& b : buffers_) release(b);
      buffers_.clear();
      std::size_t slot = 0;
      for (std::uint32_t k = 0; k < n; ++k) {
        while (slot < slot_used_.size() && slot_used_[slot]) ++slot;
        if (slot == slot_used_.size()) {  // orphans still mapped hold the memory
          for (Buffer& b : buffers_) release(b);
          buffers_.clear();
          return -ENOMEM;
        }
        slot_used_[slot] = true;
        Buffer b;
        b.slot = static_cast<int>(slot);
        b.size = size_image();
        b.data = pool_.data() + slot * b.size;
        std::memset(b.data, 0, b.size);
        buffers_.push_back(b);  // within the reserved capacity
      }
      req->count = n;
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF:
    case VIDIOC_DQBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP) return -EINVAL;
      if (request == VIDIOC_DQBUF) {
        if (!streaming_) return -EINVAL;
        const int i = oldest(BufState::kDone);
        if (i < 0) return -EAGAIN;
        Buffer& b = buffers_[static_cast<std::size_t>(i)];
        if (dqbuf_eio_pending_ > 0) {  // the struct is not filled in, as the kernel does on errors
          --dqbuf_eio_pending_;
          if (dqbuf_eio_dequeues_) b.state = BufState::kUser;
          return -EIO;
        }
        b.state = BufState::kUser;
        buf->index = static_cast<std::uint32_t>(i);
        buf->bytesused = b.bytesused;
        buf->length = static_cast<std::uint32_t>(b.size);
        buf->m.offset = static_cast<std::uint32_t>(i) * kOffsetStride;
        buf->sequence = b.sequence;
        buf->field = V4L2_FIELD_NONE;
        buf->flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        buf->timestamp.tv_sec = static_cast<long>(b.stamp_us / 1000000);
        buf->timestamp.tv_usec = static_cast<long>(b.stamp_us % 1000000);
        return 0;
      }
      if (buf->index >= buffers_.size()) return -EINVAL;
      Buffer& b = buffers_[buf->index];
      if (request == VIDIOC_QUERYBUF) {
        buf->length = static_cast<std::uint32_t>(b.size);
        buf->m.offset = buf->index * kOffsetStride;
        buf->flags = (b.mappings > 0 ? V4L2_BUF_FLAG_MAPPED : 0u) |
                     (b.state == BufState::kQueued ? V4L2_BUF_FLAG_QUEUED : 0u) |
                     (b.state == BufState::kDone ? V4L2_BUF_FLAG_DONE : 0u);
        return 0;
      }
      if (b.state != BufState::kUser) return -EINVAL;  // queued twice
      b.state = BufState::kQueued;
      b.ticket = next_ticket_++;
      return 0;
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      if (*static_cast<int*>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE) return -EINVAL;
      if (request == VIDIOC_STREAMOFF) {
        stream_off();
        return 0;
      }
      if (buffers_.empty()) return -EINVAL;
      streaming_ = true;
      return 0;
    }
    default:
      return -ENOTTY;
  }
}

int SimV4l2Device::mmap(int fd, std::size_t length, off_t offset, void** addr) {
  const int c = check_fd(fd);
  if (c != 0) return c;
  if (offset < 0 || offset % kOffsetStride != 0) return -EINVAL;
  const std::size_t i = static_cast<std::size_t>(offset / kOffsetStride);
  if (i >= buffers_.size() || length == 0 || length > buffers_[i].size) return -EINVAL;
  ++buffers_[i].mappings;
  *addr = buffers_[i].data;
  return 0;
}

int SimV4l2Device::munmap(void* addr, std::size_t /*length*/) {
  for (Buffer& b : buffers_) {
    if (b.data == addr && b.mappings > 0) {
      --b.mappings;
      return 0;
    }
  }
  for (std::size_t i = 0; i < orphans_.size(); ++i) {
    if (orphans_[i].data == addr && orphans_[i].mappings > 0) {
      if (--orphans_[i].mappings == 0) {
        release(orphans_[i]);
        orphans_.erase(orphans_.begin() + static_cast<long>(i));
      }
      return 0;
    }
  }
  return -EINVAL;
}

int SimV4l2Device::poll(int fd, short /*events*/, int timeout_ms, short* revents) {
  last_poll_timeout_ms_ = timeout_ms;
  if (eintr_polls_pending_ > 0) {
    --eintr_polls_pending_;
    return -EINTR;
  }
  const int c = check_fd(fd);
  if (c == -EBADF) {
    *revents = POLLNVAL;
    return 1;
  }
  if (c != 0) {  // a disconnected device: error and hang-up, DQBUF then says ENODEV
    *revents = POLLERR | POLLHUP;
    return 1;
  }
  if (!streaming_) {
    *revents = POLLERR;
    return 1;
  }
  if (oldest(BufState::kDone) < 0 && config_.auto_produce) (void)produce_frame();
  if (oldest(BufState::kDone) >= 0) {
    *revents = POLLIN | POLLRDNORM;
    return 1;
  }
  *revents = 0;
  return 0;  // simulated time: the timeout elapses at once
}

}  // namespace hybridloc::sim
