// LineChannel: buffered line reading and whole-line writes over POSIX descriptors.
#include "line_channel.h"

#include <errno.h>
#include <unistd.h>

#include <cstring>

namespace hybridloc::firmware {

LineChannel::Next LineChannel::next(const char** line, std::size_t* size) {
  for (;;) {
    // A complete line in the buffer?
    const char* start = buf_ + begin_;
    const void* nl = std::memchr(start, '\n', end_ - begin_);
    if (nl != nullptr) {
      const std::size_t n = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      begin_ += n + 1;
      if (skipping_) {
        skipping_ = false;
        return Next::kTooLong;
      }
      *line = start;
      *size = n;
      return Next::kLine;
    }
    if (eof_) {
      if (end_ > begin_ && !skipping_) {  // the last request had no newline
        *line = start;
        *size = end_ - begin_;
        begin_ = end_;
        return Next::kLine;
      }
      const bool was_skipping = skipping_;
      skipping_ = false;
      begin_ = end_ = 0;
      return was_skipping ? Next::kTooLong : Next::kEnd;
    }
    // Make room: move what is unread to the front; drop it when one line fills the buffer.
    if (begin_ > 0) {
      std::memmove(buf_, buf_ + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ > kRequestMaxBytes) {
      skipping_ = true;
      end_ = 0;
    }
    const ssize_t r = ::read(in_, buf_ + end_, cap_ - end_);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return Next::kError;
    if (r == 0) {
      eof_ = true;
      continue;
    }
    end_ += static_cast<std::size_t>(r);
  }
}

bool LineChannel::write_line(const char* text, std::size_t size) {
  const char nl = '\n';
  const char* parts[2] = {text, &nl};
  const std::size_t sizes[2] = {size, 1};
  for (int p = 0; p < 2; ++p) {
    std::size_t done = 0;
    while (done < sizes[p]) {
      const ssize_t w = ::write(out_, parts[p] + done, sizes[p] - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return false;
      done += static_cast<std::size_t>(w);
    }
  }
  return true;
}

bool serve(LineChannel& channel, LocalizationService& service, char* answer, std::size_t answer_capacity) {
  JsonWriter out{Span<char>(answer, answer_capacity)};
  while (!service.stop_requested()) {
    const char* line = nullptr;
    std::size_t size = 0;
    const LineChannel::Next n = channel.next(&line, &size);
    if (n == LineChannel::Next::kEnd) return true;
    if (n == LineChannel::Next::kError) return false;
    if (n == LineChannel::Next::kTooLong) {
      service.refuse_too_long(out);
    } else {
      if (size > 0 && line[size - 1] == '\r') --size;
      bool blank = true;
      for (std::size_t i = 0; i < size; ++i) blank = blank && (line[i] == ' ' || line[i] == '\t');
      if (blank) continue;  // an empty line is no request
      service.handle(Span<const char>(line, size), out);
    }
    if (!channel.write_line(out.c_str(), out.size())) return false;
  }
  return true;
}

}  // namespace hybridloc::firmware
