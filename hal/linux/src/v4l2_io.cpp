// LinuxV4l2Io: the kernel's open/close/ioctl/mmap/munmap/poll, errors as -errno.
#include "hybridloc/hal/v4l2_io.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

#include "poll_util.h"

namespace hybridloc::hal {

int LinuxV4l2Io::open(const char* path, int flags) {
  const int fd = ::open(path, flags | O_CLOEXEC);
  return fd >= 0 ? fd : -errno;
}

int LinuxV4l2Io::close(int fd) {
  return ::close(fd) == 0 ? 0 : -errno;
}

int LinuxV4l2Io::ioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r < 0 ? -errno : 0;
}

int LinuxV4l2Io::mmap(int fd, std::size_t length, off_t offset, void** addr) {
  void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
  if (p == MAP_FAILED) return -errno;
  *addr = p;
  return 0;
}

int LinuxV4l2Io::munmap(void* addr, std::size_t length) {
  return ::munmap(addr, length) == 0 ? 0 : -errno;
}

int LinuxV4l2Io::poll(int fd, short events, int timeout_ms, short* revents) {
  // EINTR retries with the time that is left, not the whole timeout again.
  const int r = linux_io::poll_one(fd, events, timeout_ms, revents);
  if (r == 0) *revents = 0;
  return r;
}

}  // namespace hybridloc::hal
