// CAN frames in candump notation for tests: "705#7F" -> CanFrame and back.
// Include it after the other headers and before CppUTest's (it uses CHECK_TEXT).
#pragma once

#include <cstring>

#include "hybridloc/hal/can_frame.h"
#include "hybridloc/hal/candump.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace hybridloc::test {

// The frame written in candump notation; a malformed text fails the test.
inline hal::CanFrame frame(const char* s) {
  const Result<hal::CanFrame> f = hal::parse_can_frame_text(Span<const char>(s, std::strlen(s)));
  CHECK_TEXT(f.ok(), s);
  return f.value();
}

// The frame in candump notation, or "<invalid>" (one static buffer: use the text at once).
inline const char* notation(const Result<hal::CanFrame>& f) {
  static char buf[hal::kCandumpLineCapacity];
  if (!f.ok() || !hal::format_can_frame_text(f.value(), buf).ok()) return "<invalid>";
  return buf;
}

}  // namespace hybridloc::test
