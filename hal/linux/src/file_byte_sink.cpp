#include "hybridloc/hal/file_byte_sink.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hybridloc::hal {

FileByteSink::~FileByteSink() {
  if (fd_ >= 0) ::close(fd_);
}

Status FileByteSink::open(const char* path) {
  if (path == nullptr || fd_ >= 0) return Status::kInvalidArgument;
  int fd = -1;
  do {
    fd = ::open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    errno_ = errno;
    return Status::kIoError;
  }
  fd_ = fd;
  state_ = FileByteSinkState::kOpen;
  errno_ = 0;
  buffered_ = 0;
  file_offset_ = 0;
  durable_ = 0;
  written_ = 0;
  return Status::kOk;
}

// Cuts the file back to the last durable boundary; the sink writes nothing more.
Status FileByteSink::fail(int error_number) {
  if (errno_ == 0) errno_ = error_number;
  state_ = FileByteSinkState::kFailed;
  buffered_ = 0;
  int r = 0;
  do {
    r = ::ftruncate(fd_, static_cast<off_t>(durable_));
  } while (r != 0 && errno == EINTR);
  if (r == 0) file_offset_ = durable_;
  return Status::kIoError;
}

Status FileByteSink::write_all(const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(errno);
    }
    if (n == 0) return fail(EIO);
    data += n;
    size -= static_cast<std::size_t>(n);
    file_offset_ += static_cast<std::uint64_t>(n);
  }
  return Status::kOk;
}

Status FileByteSink::flush_buffer() {
  if (buffered_ == 0) return Status::kOk;
  const std::size_t n = buffered_;
  buffered_ = 0;
  return write_all(buffer_.data(), n);
}

Status FileByteSink::write(Span<const std::uint8_t> bytes) {
  if (state_ != FileByteSinkState::kOpen) return Status::kIoError;
  if (bytes.size() > buffer_.size() - buffered_) {
    HL_TRY(flush_buffer());
  }
  if (bytes.size() > buffer_.size()) {
    HL_TRY(write_all(bytes.data(), bytes.size()));
  } else if (!bytes.empty()) {
    std::memcpy(buffer_.data() + buffered_, bytes.data(), bytes.size());
    buffered_ += bytes.size();
  }
  written_ += bytes.size();
  return Status::kOk;
}

Status FileByteSink::commit() {
  if (state_ != FileByteSinkState::kOpen) return Status::kIoError;
  HL_TRY(flush_buffer());
  durable_ = file_offset_;
  return Status::kOk;
}

Status FileByteSink::sync() {
  HL_TRY(commit());
  int r = 0;
  do {
    r = ::fsync(fd_);
  } while (r != 0 && errno == EINTR);
  if (r != 0) return fail(errno);
  return Status::kOk;
}

Status FileByteSink::close() {
  if (fd_ < 0) return Status::kInvalidArgument;
  Status result = state_ == FileByteSinkState::kOpen ? commit() : Status::kIoError;
  if (::close(fd_) != 0 && ok(result)) {
    errno_ = errno;
    result = Status::kIoError;
  }
  fd_ = -1;
  state_ = FileByteSinkState::kClosed;
  return result;
}

const char* FileByteSink::reason() const {
  return file_error_reason(errno_);
}

const char* file_error_reason(int error_number) {
  switch (error_number) {
    case 0:
      return "ok";
    case ENOSPC:
      return "No space left on device";
    case EFBIG:
      return "File too large";
    case EDQUOT:
      return "Disk quota exceeded";
    case EIO:
      return "Input/output error";
    case EEXIST:
      return "File exists";
    case ENOENT:
      return "No such file or directory";
    case EACCES:
      return "Permission denied";
    case EPERM:
      return "Operation not permitted";
    case EROFS:
      return "Read-only file system";
    case ELOOP:
      return "Too many levels of symbolic links";
    case EISDIR:
      return "Is a directory";
    case ENOTDIR:
      return "Not a directory";
    case ENAMETOOLONG:
      return "File name too long";
    case EMFILE:
      return "Too many open files";
    case EBADF:
      return "Bad file descriptor";
    default:
      return "I/O error";
  }
}

}  // namespace hybridloc::hal
