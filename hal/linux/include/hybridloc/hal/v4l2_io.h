// V4l2Io: every system call the V4L2 driver makes, behind one small interface, so the driver
// runs unchanged against the kernel (LinuxV4l2Io) or a simulated device (host_sim).
// Every call returns 0 or a positive count on success and -errno on failure; nothing blocks
// longer than poll()'s timeout.
#pragma once

#include <sys/types.h>

#include <cstddef>

namespace hybridloc::hal {

class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  // open(2): a file descriptor (>= 0) or -errno.
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  // ioctl(2) with a V4L2 request and its struct: 0 or -errno.
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  // mmap(2) of `length` bytes at `offset` (PROT_READ | PROT_WRITE, MAP_SHARED): 0 and *addr, or -errno.
  virtual int mmap(int fd, std::size_t length, off_t offset, void** addr) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  // poll(2) of one descriptor: 1 and *revents when ready, 0 on timeout, -errno.
  virtual int poll(int fd, short events, int timeout_ms, short* revents) = 0;
};

// The real system calls (hal/linux/src/v4l2_io.cpp); ioctl and poll retry on EINTR (poll with the time
// that is left). A simulated V4l2Io may return -EINTR: V4l2StereoCamera retries those too.
class LinuxV4l2Io final : public V4l2Io {
 public:
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  int mmap(int fd, std::size_t length, off_t offset, void** addr) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(int fd, short events, int timeout_ms, short* revents) override;
};

}  // namespace hybridloc::hal
