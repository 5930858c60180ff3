// The program's RecordFile (hybridloc/firmware/recorder.h): a new file in the record directory
// (`--record-dir`, default "."), created with O_EXCL | O_NOFOLLOW (an existing name is refused) and
// written through the static buffer of firmware/app/storage.h by hal::FileByteSink, which cuts the
// file back to its last complete record on a write error.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/span.h"
#include "hybridloc/firmware/recorder.h"
#include "hybridloc/hal/file_byte_sink.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kRecordPathCapacity = 4096;  // directory, '/', name and the zero

class DirRecordFile final : public RecordFile {
 public:
  explicit DirRecordFile(Span<std::uint8_t> buffer) : sink_(buffer) {}
  // The directory the names are created in (kept by pointer: the program's argument).
  void set_dir(const char* dir) { dir_ = dir; }

  Status open(const char* name) override;
  Status write(Span<const std::uint8_t> bytes) override { return sink_.write(bytes); }
  Status commit() override { return sink_.commit(); }
  Status sync() override { return sink_.sync(); }
  Status close() override { return sink_.close(); }
  const char* reason() const override { return reason_ != nullptr ? reason_ : sink_.reason(); }
  std::uint64_t bytes_durable() const override { return sink_.bytes_durable(); }

 private:
  hal::FileByteSink sink_;
  const char* dir_ = ".";
  const char* reason_ = nullptr;  // a refusal before the sink was asked
  char path_[kRecordPathCapacity] = {};
};

}  // namespace hybridloc::firmware
