#include "hybridloc/hal/file_byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

namespace hybridloc::hal {

FileByteSource::~FileByteSource() {
  close();
}

Status FileByteSource::open(const char* path) {
  close();
  errno_ = 0;
  // O_NONBLOCK: a FIFO opens at once (and is refused below) instead of waiting for a writer.
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    errno_ = errno;
    return Status::kDeviceUnavailable;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    errno_ = errno != 0 ? errno : EINVAL;
    ::close(fd);
    return Status::kIoError;
  }
  fd_ = fd;
  size_ = static_cast<std::uint64_t>(st.st_size);
  return Status::kOk;
}

void FileByteSource::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  size_ = 0;
}

Result<std::size_t> FileByteSource::read_at(std::uint64_t offset, Span<std::uint8_t> out) {
  if (fd_ < 0) return Status::kIoError;
  if (offset >= size_) return std::size_t{0};
  std::size_t want = out.size();
  if (want > size_ - offset) want = static_cast<std::size_t>(size_ - offset);
  std::size_t done = 0;
  while (done < want) {
    const ssize_t n = ::pread(fd_, out.data() + done, want - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      errno_ = errno;
      return Status::kIoError;
    }
    if (n == 0) break;  // the file shrank
    done += static_cast<std::size_t>(n);
  }
  return done;
}

}  // namespace hybridloc::hal
