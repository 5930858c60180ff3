// read_regular_file: open without blocking, look, then read.
#include "regular_file.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace hybridloc::firmware {
namespace {

// Reads until the end of the file or `capacity`; a file that turns out longer (it grew after fstat) is
// refused. -1 with errno on a read error, -2 when it does not fit.
long long read_all(int fd, std::uint8_t* buf, std::size_t capacity) {
  std::size_t n = 0;
  for (;;) {
    std::uint8_t extra = 0;
    const bool full = n == capacity;
    const ssize_t r = full ? ::read(fd, &extra, 1) : ::read(fd, buf + n, capacity - n);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return -1;
    if (r == 0) return static_cast<long long>(n);
    if (full) return -2;
    n += static_cast<std::size_t>(r);
  }
}

}  // namespace

const char* file_kind_name(unsigned mode) {
  switch (mode & S_IFMT) {
    case S_IFREG:
      return "a regular file";
    case S_IFDIR:
      return "a directory";
    case S_IFIFO:
      return "a FIFO";
    case S_IFCHR:
      return "a character device";
    case S_IFBLK:
      return "a block device";
    case S_IFSOCK:
      return "a socket";
    default:
      return "not a regular file";
  }
}

std::size_t read_regular_file(const char* what, const char* path, void* dst, std::size_t capacity,
                              char* error, std::size_t error_cap) {
  error[0] = '\0';
  // O_NONBLOCK: a FIFO without a writer (or a device) must not hang the start; O_NOCTTY: a terminal
  // never becomes the controlling one.
  const int fd = ::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    std::snprintf(error, error_cap, "%s %s: %s", what, path, std::strerror(errno));
    return 0;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    std::snprintf(error, error_cap, "%s %s: %s", what, path, std::strerror(errno));
    ::close(fd);
    return 0;
  }
  if (!S_ISREG(st.st_mode)) {
    std::snprintf(error, error_cap, "%s %s: %s, not a regular file", what, path, file_kind_name(st.st_mode));
    ::close(fd);
    return 0;
  }
  if (static_cast<std::uint64_t>(st.st_size) > capacity) {
    std::snprintf(error, error_cap, "%s %s: %lld bytes, more than the %zu this firmware holds", what, path,
                  static_cast<long long>(st.st_size), capacity);
    ::close(fd);
    return 0;
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    std::snprintf(error, error_cap, "%s %s: %s", what, path, std::strerror(errno));
    ::close(fd);
    return 0;
  }
  const long long n = read_all(fd, static_cast<std::uint8_t*>(dst), capacity);
  if (n < 0) {
    if (n == -2) {
      std::snprintf(error, error_cap, "%s %s: grew past the %zu bytes this firmware holds while read", what,
                    path, capacity);
    } else {
      std::snprintf(error, error_cap, "%s %s: %s", what, path, std::strerror(errno));
    }
    ::close(fd);
    return 0;
  }
  ::close(fd);
  return static_cast<std::size_t>(n);
}

}  // namespace hybridloc::firmware
