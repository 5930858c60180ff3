// LineFramer: request lines from a byte stream in a fixed buffer (see line_framer.h).
#include "line_framer.h"

#include <cstring>

namespace hybridloc::firmware {

std::size_t LineFramer::settle() {
  const void* nl = std::memchr(buf_ + scan_, '\n', end_ - scan_);
  if (nl != nullptr) return static_cast<std::size_t>(static_cast<const char*>(nl) - buf_);
  scan_ = end_;
  // No newline yet. With max + 2 bytes held the line is too long even if the last one is the CR
  // of a CRLF: drop what is held and skip to the newline.
  if (!skipping_ && end_ - begin_ >= max_ + 2) skipping_ = true;
  if (skipping_) begin_ = end_ = scan_ = 0;
  return kNoNewline;
}

LineFramer::Next LineFramer::take(std::size_t content_end, std::size_t consumed, const char** line,
                                  std::size_t* size) {
  const std::size_t start = begin_;
  if (content_end > start && buf_[content_end - 1] == '\r') --content_end;  // CRLF
  begin_ = scan_ = consumed;
  if (skipping_ || content_end - start > max_) {
    skipping_ = false;
    return Next::kTooLong;
  }
  *line = buf_ + start;
  *size = content_end - start;
  return Next::kLine;
}

LineFramer::Next LineFramer::next(const char** line, std::size_t* size) {
  const std::size_t nl = settle();
  if (nl != kNoNewline) return take(nl, nl + 1, line, size);
  if (!eof_) return Next::kNeedMore;
  if (skipping_ || end_ > begin_) return take(end_, end_, line, size);  // no final newline
  begin_ = end_ = scan_ = 0;
  return Next::kEnd;
}

char* LineFramer::space(std::size_t* room) {
  (void)settle();
  if (begin_ > 0) {
    std::memmove(buf_, buf_ + begin_, end_ - begin_);
    end_ -= begin_;
    scan_ -= begin_;
    begin_ = 0;
  }
  *room = cap_ - end_;
  return buf_ + end_;
}

void LineFramer::commit(std::size_t bytes) {
  end_ += bytes <= cap_ - end_ ? bytes : cap_ - end_;
}

bool LineFramer::ready() const {
  return eof_ || std::memchr(buf_ + begin_, '\n', end_ - begin_) != nullptr;
}

bool LineFramer::partial() const {
  if (skipping_) return true;
  if (end_ == begin_) return false;
  return std::memchr(buf_ + begin_, '\n', end_ - begin_) == nullptr;
}

void LineFramer::reset() {
  begin_ = end_ = scan_ = 0;
  skipping_ = false;
  eof_ = false;
}

}  // namespace hybridloc::firmware
