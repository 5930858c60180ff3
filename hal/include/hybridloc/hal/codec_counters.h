// Counters for the stateless codecs. A decoder function only returns a Status; the driver
// that calls it owns one CodecCounters per codec and notes every result, so bad frames are
// counted, reported and never silent.
#pragma once

#include <cstdint>

#include "hybridloc/base/status.h"

namespace hybridloc::hal {

struct CodecCounters {
  std::uint32_t ok = 0;        // inputs decoded
  std::uint32_t rejected = 0;  // inputs refused (any error)
  Status last_error = Status::kOk;

  // Counts `s` and passes it through: `HL_TRY(counters.note(decode(...)))`.
  Status note(Status s) {
    if (s == Status::kOk) {
      ++ok;
    } else {
      ++rejected;
      last_error = s;
    }
    return s;
  }
};

}  // namespace hybridloc::hal
