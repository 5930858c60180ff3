// The command channel: newline-terminated request lines in from one descriptor, answer lines out on
// another, with fixed buffers. A line longer than kRequestMaxBytes is skipped to its newline and
// answered with an error; a request without a final newline at the end of input is still answered.
#pragma once

#include <cstddef>

#include "hybridloc/firmware/service.h"

namespace hybridloc::firmware {

class LineChannel {
 public:
  LineChannel(int in_fd, int out_fd, char* buffer, std::size_t capacity)
      : in_(in_fd), out_(out_fd), buf_(buffer), cap_(capacity) {}

  enum class Next { kLine, kTooLong, kEnd, kError };
  // The next line (without its newline) in *line / *size.
  Next next(const char** line, std::size_t* size);
  // Writes the text and a newline; false when the peer is gone or the write fails.
  bool write_line(const char* text, std::size_t size);

 private:
  int in_;
  int out_;
  char* buf_;
  std::size_t cap_;
  std::size_t begin_ = 0;  // unread bytes are buf_[begin_, end_)
  std::size_t end_ = 0;
  bool skipping_ = false;  // inside an over-long line
  bool eof_ = false;
};

// Answers every line until stop or the end of input; false on an I/O error.
bool serve(LineChannel& channel, LocalizationService& service, char* answer, std::size_t answer_capacity);

}  // namespace hybridloc::firmware
