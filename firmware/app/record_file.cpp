// DirRecordFile (record_file.h).
#include "record_file.h"

#include <cstdio>

namespace hybridloc::firmware {

Status DirRecordFile::open(const char* name) {
  reason_ = nullptr;
  const int n = std::snprintf(path_, sizeof path_, "%s/%s", dir_, name);
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof path_) {
    reason_ = "the record directory's path is too long";
    return Status::kInvalidArgument;
  }
  if (sink_.is_open()) (void)sink_.close();
  return sink_.open(path_);
}

}  // namespace hybridloc::firmware
