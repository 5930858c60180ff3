// GrayImageRef and GrayImage<W, H>: 8-bit gray images in caller-owned storage, shared by every
// firmware layer (hal captures and rectifies them, algo extracts features from them).
//
// Image frame: x_px to the right, y_px down, origin at the top-left pixel; rows are packed
// (stride == width). A GrayImageRef is size-erased (like VectorRef): code that fills an image
// takes a GrayImageRef& and works for every capacity. GrayImage<W, H> holds its pixels inside
// the object: put it in static storage (it is big).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"

namespace hybridloc {

class GrayImageRef {
 public:
  // Wraps caller storage of `capacity_px` bytes; the image starts empty (0 x 0).
  GrayImageRef(std::uint8_t* data, std::size_t capacity_px) : data_(data), capacity_px_(capacity_px) {}
  GrayImageRef(const GrayImageRef&) = delete;
  GrayImageRef& operator=(const GrayImageRef&) = delete;

  std::uint32_t width_px() const { return width_px_; }
  std::uint32_t height_px() const { return height_px_; }
  std::size_t size_px() const { return static_cast<std::size_t>(width_px_) * height_px_; }
  std::size_t capacity_px() const { return capacity_px_; }
  std::uint8_t* data() { return data_; }
  const std::uint8_t* data() const { return data_; }
  std::uint8_t* row(std::uint32_t y_px) { return data_ + static_cast<std::size_t>(y_px) * width_px_; }
  const std::uint8_t* row(std::uint32_t y_px) const {
    return data_ + static_cast<std::size_t>(y_px) * width_px_;
  }
  // No bounds check: callers iterate within width_px() x height_px().
  std::uint8_t at(std::uint32_t x_px, std::uint32_t y_px) const { return row(y_px)[x_px]; }
  std::uint8_t& at(std::uint32_t x_px, std::uint32_t y_px) { return row(y_px)[x_px]; }

  // Sets the size (pixels keep whatever they held). kBufferTooSmall if it does not fit.
  Status set_size(std::uint32_t width_px, std::uint32_t height_px) {
    if (static_cast<std::size_t>(width_px) * height_px > capacity_px_) return Status::kBufferTooSmall;
    width_px_ = width_px;
    height_px_ = height_px;
    return Status::kOk;
  }

 private:
  std::uint8_t* data_;
  std::size_t capacity_px_;
  std::uint32_t width_px_ = 0;
  std::uint32_t height_px_ = 0;
};

template <std::size_t W, std::size_t H>
class GrayImage : public GrayImageRef {
  static_assert(W > 0 && H > 0, "an image needs pixels");

 public:
  GrayImage() : GrayImageRef(storage_, W * H) {}

 private:
  std::uint8_t storage_[W * H];
};

}  // namespace hybridloc
