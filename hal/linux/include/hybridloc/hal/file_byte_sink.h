// FileByteSink: a ByteSink writing a new file through a caller's buffer, so that the file ends at a
// complete record whatever happens:
//   - write() only buffers (a write larger than the buffer goes through to the file whole, after the
//     buffered bytes);
//   - commit() says "the bytes so far end a complete record": the buffer is written out and, once it
//     is, that offset becomes the durable boundary;
//   - sync() is commit() then fsync();
//   - any write error (ENOSPC, EFBIG, EIO...) truncates the file back to the last durable boundary,
//     and the sink is failed: every later write/commit/sync returns kIoError; error_number() and
//     reason() say why.
// write(2) is retried on EINTR and after short writes. No heap; the buffer is the caller's.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/mcap_writer.h"

namespace hybridloc::hal {

enum class FileByteSinkState : std::uint8_t {
  kClosed,  // not opened yet, or closed
  kOpen,    // writes are accepted
  kFailed,  // a write error: the file was cut back to bytes_durable(); still open until close()
};

class FileByteSink final : public ByteSink {
 public:
  // `buffer` must outlive the sink (static storage in the firmware); an empty buffer writes through.
  explicit FileByteSink(Span<std::uint8_t> buffer) : buffer_(buffer) {}
  ~FileByteSink();
  FileByteSink(const FileByteSink&) = delete;
  FileByteSink& operator=(const FileByteSink&) = delete;

  // Creates `path` (O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode 0644): an existing file
  // is refused. kIoError with error_number() kept; kInvalidArgument for a null path or when not closed.
  Status open(const char* path);

  // Buffers `bytes` (writing the buffer out first when they do not fit). kIoError after a write error
  // (or when not open).
  Status write(Span<const std::uint8_t> bytes) override;
  // Writes the buffer out; on success bytes_durable() == bytes_written().
  Status commit();
  // commit(), then fsync(2). An fsync error fails the sink like a write error.
  Status sync();
  // commit() (when open), then close(2). kOk only when every byte written reached the file; the file
  // descriptor is closed in every case, and the state is kClosed after (error_number() stays).
  Status close();

  FileByteSinkState state() const { return state_; }
  bool is_open() const { return fd_ >= 0; }
  // The errno of the first error (0: none).
  int error_number() const { return errno_; }
  // That error in words: "No space left on device", "File too large", ...; "ok" when none.
  const char* reason() const;
  // File offset of the last complete record committed (the file's size after a write error).
  std::uint64_t bytes_durable() const { return durable_; }
  // Bytes accepted by write() since open() (in the file or in the buffer).
  std::uint64_t bytes_written() const { return written_; }

 private:
  Status flush_buffer();
  Status write_all(const std::uint8_t* data, std::size_t size);
  Status fail(int error_number);

  Span<std::uint8_t> buffer_;
  std::size_t buffered_ = 0;
  int fd_ = -1;
  FileByteSinkState state_ = FileByteSinkState::kClosed;
  int errno_ = 0;
  std::uint64_t file_offset_ = 0;  // bytes handed to the file
  std::uint64_t durable_ = 0;
  std::uint64_t written_ = 0;
};

// errno in words for the sink's reason() (the common file errors; "I/O error" otherwise). Never null.
const char* file_error_reason(int error_number);

}  // namespace hybridloc::hal
