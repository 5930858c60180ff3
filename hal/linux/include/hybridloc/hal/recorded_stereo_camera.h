// RecordedStereoCamera: a StereoCamera that serves frames from binary PGM (P5) files.
//
// The frame list is a text file, one frame a line; '#' starts a comment, blank lines are skipped:
//   left_0001.pgm right_0001.pgm    a left/right pair (same size)
//   both_0002.pgm                   one side-by-side image (width even: left half, right half)
// Relative paths are relative to the list's directory. start() reads the list (kDeviceUnavailable
// if it cannot be opened, kParseError for a malformed line, kCapacityExceeded past
// kRecordedMaxFrames or kRecordedListBytes, kEmptyInput for no frames). capture() reads the next
// frame: kParseError (with last_message()) for a malformed or truncated file, which is skipped;
// kDeviceUnavailable if the file is missing (the same frame is tried again: "unplug" and
// "replug" of a recording); at the end kTimeout, or the first frame again with `loop`.
// maxval < 255 is scaled to 0..255. Pixels are read straight into the caller's frame: no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/stereo_camera.h"

namespace hybridloc::hal {

inline constexpr std::size_t kRecordedListBytes = 16384;  // the frame list file, at most

struct RecordedCameraConfig {
  const char* frame_list_path = nullptr;  // copied at construction
  bool loop = false;                      // after the last frame, start again
};

class RecordedStereoCamera final : public StereoCamera {
 public:
  RecordedStereoCamera(const Clock& clock, const RecordedCameraConfig& config);

  std::size_t frame_count() const { return count_; }
  std::size_t next_index() const { return index_; }
  const char* last_message() const { return message_; }

 private:
  struct Entry {
    char left[kCameraPathCapacity];
    char right[kCameraPathCapacity];  // empty: `left` is a side-by-side image
  };

  Status do_start() override;
  Status do_capture(StereoFrameRef& frame, std::uint32_t timeout_ms) override;
  void do_stop() override {}

  Status parse_list(std::size_t size);
  Status add_path(const char* begin, std::size_t length, char* out);
  Status read_pair(const Entry& e, StereoFrameRef& frame);
  Status read_side_by_side(const Entry& e, StereoFrameRef& frame);
  Status report(Status s, const char* path, const char* reason);

  const Clock& clock_;
  bool loop_;
  char list_path_[kCameraPathCapacity] = {};
  bool list_path_ok_ = false;
  std::size_t dir_length_ = 0;  // bytes of list_path_ up to and including the last '/'
  char list_[kRecordedListBytes];
  Entry entries_[kRecordedMaxFrames];
  std::size_t count_ = 0;
  std::size_t index_ = 0;
  bool missing_ = false;  // the last capture found its file missing
  std::uint8_t row_[2 * kCameraMaxEyeWidthPx];
  char message_[kCameraMessageCapacity] = "ok";
};

}  // namespace hybridloc::hal
