#include "hybridloc/hal/file_byte_sink.h"

namespace hybridloc::hal {

// Stubs: implemented in the next commit.
FileByteSink::~FileByteSink() = default;
Status FileByteSink::open(const char*) {
  return Status::kIoError;
}
Status FileByteSink::write(Span<const std::uint8_t>) {
  return Status::kIoError;
}
Status FileByteSink::commit() {
  return Status::kIoError;
}
Status FileByteSink::sync() {
  return Status::kIoError;
}
Status FileByteSink::close() {
  return Status::kIoError;
}
const char* FileByteSink::reason() const {
  return file_error_reason(errno_);
}
Status FileByteSink::flush_buffer() {
  return Status::kIoError;
}
Status FileByteSink::write_all(const std::uint8_t*, std::size_t) {
  return Status::kIoError;
}
Status FileByteSink::fail(int) {
  return Status::kIoError;
}
const char* file_error_reason(int) {
  return "I/O error";
}

}  // namespace hybridloc::hal
