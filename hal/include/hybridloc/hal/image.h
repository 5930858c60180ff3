// 8-bit gray images and stereo frames in caller-owned storage, and the pure pixel codecs
// of the camera: YUYV side-by-side split and the PGM (P5) header.
//
// Image frame: x_px to the right, y_px down, origin at the top-left pixel; rows are packed
// (stride == width). A GrayImageRef is size-erased (like VectorRef): code that fills an image
// takes a GrayImageRef& and works for every capacity. GrayImage<W, H> and StereoFrame<W, H>
// hold their pixels inside the object: put them in static storage (they are big).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal {

// The gray image view lives in base (algo reads images too): the same type here.
using ::hybridloc::GrayImage;
using ::hybridloc::GrayImageRef;

// A left/right pair from one exposure. Left and right are the eyes as seen from behind the
// camera; both have the same size after a capture.
class StereoFrameRef {
 public:
  StereoFrameRef(std::uint8_t* left, std::uint8_t* right, std::size_t capacity_px_per_eye)
      : left_(left, capacity_px_per_eye), right_(right, capacity_px_per_eye) {}
  StereoFrameRef(const StereoFrameRef&) = delete;
  StereoFrameRef& operator=(const StereoFrameRef&) = delete;

  GrayImageRef& left() { return left_; }
  GrayImageRef& right() { return right_; }
  const GrayImageRef& left() const { return left_; }
  const GrayImageRef& right() const { return right_; }
  std::size_t capacity_px_per_eye() const { return left_.capacity_px(); }
  Status set_size(std::uint32_t eye_width_px, std::uint32_t height_px) {
    HL_TRY(left_.set_size(eye_width_px, height_px));
    return right_.set_size(eye_width_px, height_px);
  }

  std::uint64_t stamp_us = 0;  // capture time on the driver's Clock (microseconds)
  std::uint32_t sequence = 0;  // frames delivered by this camera before this one (0, 1, 2, ...)

 private:
  GrayImageRef left_;
  GrayImageRef right_;
};

template <std::size_t W, std::size_t H>
class StereoFrame : public StereoFrameRef {
  static_assert(W > 0 && H > 0, "a frame needs pixels");

 public:
  StereoFrame() : StereoFrameRef(left_storage_, right_storage_, W * H) {}

 private:
  std::uint8_t left_storage_[W * H];
  std::uint8_t right_storage_[W * H];
};

// Splits one YUYV (Y0 U Y1 V) side-by-side frame of `width_px` x `height_px` (both eyes,
// width even, rows `bytes_per_line` apart) into the left half and the right half, keeping Y.
// kInvalidArgument for an odd width or a stride under 2 * width; kProtocolError if `yuyv`
// is shorter than the frame; kBufferTooSmall if an eye does not fit `frame`.
Status split_side_by_side_yuyv(Span<const std::uint8_t> yuyv, std::uint32_t width_px, std::uint32_t height_px,
                               std::uint32_t bytes_per_line, StereoFrameRef& frame);

// Splits one gray side-by-side image (both eyes, width even) into the two eyes.
Status split_side_by_side_gray(const GrayImageRef& both, StereoFrameRef& frame);

// Writes the gray images `left` and `right` as one YUYV side-by-side frame (U = V = 128), rows
// `bytes_per_line` apart; the simulated camera's encoder. kBufferTooSmall if `out` is short.
Status pack_side_by_side_yuyv(const GrayImageRef& left, const GrayImageRef& right,
                              std::uint32_t bytes_per_line, Span<std::uint8_t> out);

// The header of a binary PGM (P5, maxval 1..255): "P5" whitespace width whitespace height
// whitespace maxval, '#' comments to end of line between fields, then exactly one
// whitespace byte before the pixels.
struct PgmHeader {
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint32_t maxval = 0;
  std::size_t data_offset = 0;  // first pixel byte
};

// Parses the header at the start of `bytes`. kParseError for anything malformed (bad magic,
// missing or zero or huge sizes, maxval outside 1..255, or no header end within `bytes` or
// kPgmMaxHeaderBytes). `message` (optional, may be null) receives a short reason.
Status parse_pgm_header(Span<const std::uint8_t> bytes, PgmHeader* header, const char** message);

// Writes "P5\n<w> <h>\n255\n" into `out`; returns the byte count in *size.
Status encode_pgm_header(std::uint32_t width_px, std::uint32_t height_px, Span<char> out, std::size_t* size);

}  // namespace hybridloc::hal
