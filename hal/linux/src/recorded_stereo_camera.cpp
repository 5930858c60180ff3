// RecordedStereoCamera: frames from PGM files named in a frame list (POSIX file reads, no heap).
#include "hybridloc/hal/recorded_stereo_camera.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "hybridloc/hal/image.h"

namespace hybridloc::hal {
namespace {

// Reads a whole file front to back; closes on destruction.
class FileReader {
 public:
  explicit FileReader(const char* path)
      : fd_(::open(path, O_RDONLY | O_CLOEXEC)), open_errno_(fd_ < 0 ? errno : 0) {}
  ~FileReader() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;

  bool is_open() const { return fd_ >= 0; }
  int open_errno() const { return open_errno_; }
  // Up to n bytes: fewer only at the end of the file; -1 on a read error.
  long read_full(void* dst, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::read(fd_, static_cast<std::uint8_t*>(dst) + done, n - done);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) return -1;
      if (r == 0) break;
      done += static_cast<std::size_t>(r);
    }
    return static_cast<long>(done);
  }

 private:
  int fd_;
  int open_errno_;
};

// A PGM file: the header is read and parsed first; pixel reads drain what the header read left.
class PgmReader {
 public:
  explicit PgmReader(const char* path) : file_(path) {}
  FileReader& file() { return file_; }
  Status read_header(const char** reason) {
    const long got = file_.read_full(head_, sizeof(head_));
    if (got < 0) {
      *reason = "read error";
      return Status::kIoError;
    }
    got_ = static_cast<std::size_t>(got);
    HL_TRY(parse_pgm_header(Span<const std::uint8_t>(head_, got_), &header_, reason));
    pos_ = header_.data_offset;
    return Status::kOk;
  }
  const PgmHeader& header() const { return header_; }
  // Exactly n pixel bytes, scaled to 0..255; false if the file ends first (truncated).
  bool read_pixels(std::uint8_t* dst, std::size_t n) {
    std::size_t from_head = got_ - pos_ < n ? got_ - pos_ : n;
    std::memcpy(dst, head_ + pos_, from_head);
    pos_ += from_head;
    if (from_head < n &&
        file_.read_full(dst + from_head, n - from_head) != static_cast<long>(n - from_head)) {
      return false;
    }
    if (header_.maxval != 255) {
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t v = dst[i] > header_.maxval ? header_.maxval : dst[i];
        dst[i] = static_cast<std::uint8_t>((v * 255 + header_.maxval / 2) / header_.maxval);
      }
    }
    return true;
  }

 private:
  FileReader file_;
  std::uint8_t head_[kPgmMaxHeaderBytes];
  std::size_t got_ = 0;
  std::size_t pos_ = 0;
  PgmHeader header_;
};

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

Status open_status(int err) {
  return err == ENOENT || err == ENOTDIR || err == EACCES || err == ENODEV ? Status::kDeviceUnavailable
                                                                           : Status::kIoError;
}

}  // namespace

RecordedStereoCamera::RecordedStereoCamera(const Clock& clock, const RecordedCameraConfig& config)
    : clock_(clock), loop_(config.loop) {
  if (config.frame_list_path != nullptr) {
    const std::size_t n = std::strlen(config.frame_list_path);
    if (n > 0 && n < kCameraPathCapacity) {
      std::memcpy(list_path_, config.frame_list_path, n + 1);
      list_path_ok_ = true;
      const char* slash = std::strrchr(list_path_, '/');
      dir_length_ = slash == nullptr ? 0 : static_cast<std::size_t>(slash - list_path_) + 1;
    }
  }
}

Status RecordedStereoCamera::report(Status s, const char* path, const char* reason) {
  std::snprintf(message_, sizeof(message_), "%.220s: %.90s", path, reason);
  return s;
}

Status RecordedStereoCamera::do_start() {
  count_ = 0;
  index_ = 0;
  if (!list_path_ok_) return report(Status::kInvalidArgument, "(frame list)", "path empty or too long");
  FileReader f(list_path_);
  if (!f.is_open()) return report(open_status(f.open_errno()), list_path_, "cannot open the frame list");
  const long got = f.read_full(list_, sizeof(list_));
  if (got < 0) return report(Status::kIoError, list_path_, "read error");
  if (static_cast<std::size_t>(got) == sizeof(list_)) {
    return report(Status::kCapacityExceeded, list_path_, "frame list larger than kRecordedListBytes");
  }
  HL_TRY(parse_list(static_cast<std::size_t>(got)));
  if (count_ == 0) return report(Status::kEmptyInput, list_path_, "frame list names no frame");
  std::snprintf(message_, sizeof(message_), "ok");
  return Status::kOk;
}

Status RecordedStereoCamera::add_path(const char* begin, std::size_t length, char* out) {
  const bool absolute = begin[0] == '/';
  const std::size_t prefix = absolute ? 0 : dir_length_;
  if (prefix + length >= kCameraPathCapacity) return Status::kCapacityExceeded;
  std::memcpy(out, list_path_, prefix);
  std::memcpy(out + prefix, begin, length);
  out[prefix + length] = '\0';
  return Status::kOk;
}

Status RecordedStereoCamera::parse_list(std::size_t size) {
  std::size_t pos = 0;
  while (pos < size) {
    std::size_t end = pos;
    while (end < size && list_[end] != '\n') ++end;
    const char* tokens[3] = {nullptr, nullptr, nullptr};
    std::size_t lengths[3] = {0, 0, 0};
    std::size_t n = 0;
    std::size_t i = pos;
    while (i < end && list_[i] != '#') {
      if (is_blank(list_[i])) {
        ++i;
        continue;
      }
      const std::size_t start = i;
      while (i < end && !is_blank(list_[i]) && list_[i] != '#') ++i;
      if (n < 3) {
        tokens[n] = list_ + start;
        lengths[n] = i - start;
      }
      ++n;
    }
    pos = end + 1;
    if (n == 0) continue;
    if (n > 2) return report(Status::kParseError, list_path_, "a line names more than two files");
    if (count_ >= kRecordedMaxFrames) {
      return report(Status::kCapacityExceeded, list_path_, "more frames than kRecordedMaxFrames");
    }
    Entry& e = entries_[count_];
    if (add_path(tokens[0], lengths[0], e.left) != Status::kOk ||
        (n == 2 && add_path(tokens[1], lengths[1], e.right) != Status::kOk)) {
      return report(Status::kParseError, list_path_, "a path is longer than kCameraPathCapacity");
    }
    if (n == 1) e.right[0] = '\0';
    ++count_;
  }
  return Status::kOk;
}

Status RecordedStereoCamera::read_pair(const Entry& e, StereoFrameRef& frame) {
  const char* paths[2] = {e.left, e.right};
  GrayImageRef* eyes[2] = {&frame.left(), &frame.right()};
  PgmHeader first;
  for (int k = 0; k < 2; ++k) {
    PgmReader pgm(paths[k]);
    if (!pgm.file().is_open()) return report(open_status(pgm.file().open_errno()), paths[k], "cannot open");
    const char* reason = "ok";
    const Status s = pgm.read_header(&reason);
    if (s != Status::kOk) return report(s, paths[k], reason);
    const PgmHeader& h = pgm.header();
    if (h.width_px > kCameraMaxEyeWidthPx) return report(Status::kParseError, paths[k], "wider than an eye");
    if (k == 1 && (h.width_px != first.width_px || h.height_px != first.height_px)) {
      return report(Status::kParseError, paths[k], "right image size differs from the left");
    }
    first = h;
    if (eyes[k]->set_size(h.width_px, h.height_px) != Status::kOk) {
      return report(Status::kBufferTooSmall, paths[k], "image does not fit the caller's frame");
    }
    if (!pgm.read_pixels(eyes[k]->data(), eyes[k]->size_px())) {
      return report(Status::kParseError, paths[k], "truncated pixel data");
    }
  }
  return Status::kOk;
}

Status RecordedStereoCamera::read_side_by_side(const Entry& e, StereoFrameRef& frame) {
  PgmReader pgm(e.left);
  if (!pgm.file().is_open()) return report(open_status(pgm.file().open_errno()), e.left, "cannot open");
  const char* reason = "ok";
  const Status s = pgm.read_header(&reason);
  if (s != Status::kOk) return report(s, e.left, reason);
  const PgmHeader& h = pgm.header();
  if (h.width_px % 2 != 0) return report(Status::kParseError, e.left, "side-by-side width is odd");
  const std::uint32_t eye_width_px = h.width_px / 2;
  if (frame.set_size(eye_width_px, h.height_px) != Status::kOk) {
    return report(Status::kBufferTooSmall, e.left, "image does not fit the caller's frame");
  }
  for (std::uint32_t y = 0; y < h.height_px; ++y) {
    if (!pgm.read_pixels(row_, h.width_px))
      return report(Status::kParseError, e.left, "truncated pixel data");
    std::memcpy(frame.left().row(y), row_, eye_width_px);
    std::memcpy(frame.right().row(y), row_ + eye_width_px, eye_width_px);
  }
  return Status::kOk;
}

Status RecordedStereoCamera::do_capture(StereoFrameRef& frame, std::uint32_t /*timeout_ms*/) {
  if (index_ >= count_) {
    if (!loop_) {
      std::snprintf(message_, sizeof(message_), "end of the recording");
      return Status::kTimeout;
    }
    index_ = 0;
  }
  const Entry& e = entries_[index_];
  const Status s = e.right[0] == '\0' ? read_side_by_side(e, frame) : read_pair(e, frame);
  CameraCounters& c = mutable_counters();
  if (s == Status::kDeviceUnavailable) {
    if (!missing_) ++c.unplugs;
    missing_ = true;
    ++c.open_failures;
    return s;  // the same frame is tried again
  }
  if (missing_) ++c.reopens;
  missing_ = false;
  ++index_;
  if (s == Status::kParseError) ++c.parse_errors;
  if (s == Status::kIoError) ++c.io_errors;
  if (s != Status::kOk) return s;
  frame.stamp_us = clock_.now_us();
  std::snprintf(message_, sizeof(message_), "ok");
  return Status::kOk;
}

}  // namespace hybridloc::hal
