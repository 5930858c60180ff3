// LineFramer: cuts a byte stream into request lines in a fixed buffer, without I/O (the stdio
// channel and every socket client use it; fuzz/fuzz_line_framer.cpp feeds it arbitrary chunks).
//
// A line ends with "\n" or "\r\n"; its length is counted without the line ending, so a line is
// judged the same however its bytes arrive (in one read, byte by byte, the CR and LF apart). A line
// of more than `max_line_bytes` is skipped to its newline and reported once as kTooLong. At the end
// of input, bytes without a final newline are one last line (judged like the others).
#pragma once

#include <cstddef>

namespace hybridloc::firmware {

class LineFramer {
 public:
  // `capacity` must be at least max_line_bytes + 2 (the longest line, its CR and LF).
  LineFramer(char* buffer, std::size_t capacity, std::size_t max_line_bytes)
      : buf_(buffer), cap_(capacity), max_(max_line_bytes) {}

  enum class Next { kLine, kTooLong, kNeedMore, kEnd };
  // The next line (without its line ending) in *line / *size; valid until the next call to
  // space(), commit() or next().
  Next next(const char** line, std::size_t* size);

  // Where the next bytes go (moves unread bytes to the front first); *room is 0 while the buffer is
  // full of complete lines (take them with next() first).
  char* space(std::size_t* room);
  void commit(std::size_t bytes);  // `bytes` were written at space()
  void finish() { eof_ = true; }   // no more input
  bool finished() const { return eof_; }

  // A whole line (or the end of input) is held: next() has something to give.
  bool ready() const;
  // Bytes of an unfinished line are held (or an over-long line is being skipped).
  bool partial() const;
  void reset();

 private:
  static constexpr std::size_t kNoNewline = ~std::size_t{0};
  // The index of the first newline held, or kNoNewline (then an over-long line starts skipping).
  std::size_t settle();
  Next take(std::size_t content_end, std::size_t consumed, const char** line, std::size_t* size);

  char* buf_;
  std::size_t cap_;
  std::size_t max_;
  std::size_t begin_ = 0;  // unread bytes are buf_[begin_, end_)
  std::size_t end_ = 0;
  std::size_t scan_ = 0;   // buf_[begin_, scan_) holds no newline
  bool skipping_ = false;  // inside an over-long line (its bytes are dropped)
  bool eof_ = false;
};

}  // namespace hybridloc::firmware
