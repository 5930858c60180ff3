// The stdio command channel: request lines in from one descriptor (framed by LineFramer: a line of
// more than kRequestMaxBytes without its line ending is skipped to its newline and answered with an
// error; a request without a final newline at the end of input is still answered), answer lines out
// on another. A stop signal (signals.h) ends it between requests.
#pragma once

#include <cstddef>

#include "hybridloc/firmware/service.h"
#include "line_framer.h"

namespace hybridloc::firmware {

// Answers one framed line into `out`: false for a blank line (no request, no answer).
bool answer_line(LineFramer::Next kind, const char* line, std::size_t size, LocalizationService& service,
                 JsonWriter& out);

class LineChannel {
 public:
  // `stop_fd`: the stop signals' descriptor, or -1.
  LineChannel(int in_fd, int out_fd, char* buffer, std::size_t capacity, int stop_fd = -1)
      : in_(in_fd), out_(out_fd), stop_fd_(stop_fd), framer_(buffer, capacity, kRequestMaxBytes) {}

  enum class Next { kLine, kTooLong, kEnd, kError };
  // The next line (without its line ending) in *line / *size; kEnd also when a stop signal came.
  Next next(const char** line, std::size_t* size);
  // Writes the text and a newline; false when the peer is gone or the write fails.
  bool write_line(const char* text, std::size_t size);
  // While `service` records, waiting for input is cut into its idle_wait_ms() and service.idle() runs
  // between (the recorded scans); nullptr: waits for input only.
  void set_idle(LocalizationService* service) { idle_ = service; }

 private:
  bool wait_readable();  // false: a stop signal came

  int in_;
  int out_;
  int stop_fd_;
  LocalizationService* idle_ = nullptr;
  LineFramer framer_;
};

// Answers every line until stop, a stop signal or the end of input; false on an I/O error.
bool serve(LineChannel& channel, LocalizationService& service, char* answer, std::size_t answer_capacity);

}  // namespace hybridloc::firmware
