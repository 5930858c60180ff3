// LineChannel: framed line reading and whole-line writes over POSIX descriptors.
#include "line_channel.h"

#include <errno.h>
#include <poll.h>
#include <unistd.h>

#include "signals.h"

namespace hybridloc::firmware {

bool answer_line(LineFramer::Next kind, const char* line, std::size_t size, LocalizationService& service,
                 JsonWriter& out) {
  if (kind == LineFramer::Next::kTooLong) {
    service.refuse_too_long(out);
    return true;
  }
  bool blank = true;
  for (std::size_t i = 0; i < size; ++i)
    blank = blank && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r');
  if (blank) return false;  // an empty line is no request
  service.handle(Span<const char>(line, size), out);
  return true;
}

bool LineChannel::wait_readable() {
  for (;;) {
    if (stop_signal(stop_fd_) != 0) return false;
    pollfd p[2] = {{in_, POLLIN, 0}, {stop_fd_, POLLIN, 0}};
    const int wait_ms = idle_ != nullptr ? idle_->idle_wait_ms() : -1;
    const int r = ::poll(p, stop_fd_ >= 0 ? 2 : 1, wait_ms);
    if (r < 0 && errno != EINTR) return true;  // the read reports the error
    if (r > 0 && p[0].revents != 0) return true;
    if (r == 0 && idle_ != nullptr) idle_->idle();  // no request for a scan period: record a scan
  }
}

LineChannel::Next LineChannel::next(const char** line, std::size_t* size) {
  for (;;) {
    if (stop_signal(stop_fd_) != 0) return Next::kEnd;  // between requests
    const LineFramer::Next n = framer_.next(line, size);
    if (n == LineFramer::Next::kLine) return Next::kLine;
    if (n == LineFramer::Next::kTooLong) return Next::kTooLong;
    if (n == LineFramer::Next::kEnd) return Next::kEnd;
    if (!wait_readable()) return Next::kEnd;
    std::size_t room = 0;
    char* at = framer_.space(&room);
    const ssize_t r = ::read(in_, at, room);
    if (r < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (r < 0) return Next::kError;
    if (r == 0) framer_.finish();
    framer_.commit(static_cast<std::size_t>(r));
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
  channel.set_idle(&service);
  while (!service.stop_requested()) {
    const char* line = nullptr;
    std::size_t size = 0;
    const LineChannel::Next n = channel.next(&line, &size);
    if (n == LineChannel::Next::kEnd) return true;
    if (n == LineChannel::Next::kError) return false;
    const LineFramer::Next kind =
        n == LineChannel::Next::kTooLong ? LineFramer::Next::kTooLong : LineFramer::Next::kLine;
    if (!answer_line(kind, line, size, service, out)) continue;
    if (!channel.write_line(out.c_str(), out.size())) return false;
  }
  return true;
}

}  // namespace hybridloc::firmware
