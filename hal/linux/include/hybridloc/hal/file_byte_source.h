// FileByteSource: a ByteSource (mcap_reader.h) over a file, read with pread(2). No heap; the file's size
// is taken at open() (a file still growing is read up to that size).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/hal/mcap_reader.h"

namespace hybridloc::hal {

class FileByteSource final : public ByteSource {
 public:
  FileByteSource() = default;
  ~FileByteSource();
  FileByteSource(const FileByteSource&) = delete;
  FileByteSource& operator=(const FileByteSource&) = delete;

  // O_RDONLY|O_CLOEXEC|O_NONBLOCK (a FIFO does not block; it is refused). kDeviceUnavailable when the file
  // cannot be opened (error_number() keeps errno), kIoError when it is not a regular file or fstat fails.
  Status open(const char* path);
  void close();
  bool is_open() const { return fd_ >= 0; }
  int error_number() const { return errno_; }

  Result<std::size_t> read_at(std::uint64_t offset, Span<std::uint8_t> out) override;
  std::uint64_t size() const override { return size_; }

 private:
  int fd_ = -1;
  int errno_ = 0;
  std::uint64_t size_ = 0;
};

}  // namespace hybridloc::hal
