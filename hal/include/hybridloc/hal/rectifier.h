// Rectification of one eye with a map precomputed at start-up.
//
// Model (OpenCV's pinhole + Brown-Conrady with k1, k2, p1, p2, k3): a rectified output pixel
// (u, v) is the ray K_rect^-1 [u v 1]^T in the rectified eye frame; R_rect_from_cam^T takes it
// into the camera frame (x right, y down, z forward), it is projected to (x, y) = (X/Z, Y/Z),
// distorted and mapped through the camera matrix K to the source pixel. build() computes that
// source coordinate once per output pixel, in fixed point (kRectifyFracBits fractional bits),
// into caller storage; apply() is a bilinear remap with integer arithmetic, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"
#include "hybridloc/hal/image.h"

namespace hybridloc::hal {

struct PinholeIntrinsics {
  double fx_px = 0.0;  // focal length, pixels
  double fy_px = 0.0;
  double cx_px = 0.0;  // principal point, pixels (image frame of image.h)
  double cy_px = 0.0;
};

struct RadialTangentialDistortion {
  double k1 = 0.0;  // radial, on normalized coordinates
  double k2 = 0.0;
  double p1 = 0.0;  // tangential
  double p2 = 0.0;
  double k3 = 0.0;  // radial, r^6 term (OpenCV's fifth coefficient)
};

struct RectifyParams {
  PinholeIntrinsics camera;  // the source (distorted) image
  RadialTangentialDistortion distortion;
  double R_rect_from_cam[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major rotation, camera frame -> rectified
  PinholeIntrinsics rectified;                              // the output image
  std::uint32_t width_px = 0;  // output size (equal to the source size in practice)
  std::uint32_t height_px = 0;
};

// Source coordinate of one output pixel, 1/2^kRectifyFracBits px; x_q < 0 marks "outside the source".
struct RemapEntry {
  std::int32_t x_q = -1;
  std::int32_t y_q = -1;
};

// Fills a map into caller storage. Not copyable: the map lives where the storage lives.
class Rectifier {
 public:
  Rectifier(RemapEntry* storage, std::size_t capacity_px) : map_(storage), capacity_px_(capacity_px) {}
  Rectifier(const Rectifier&) = delete;
  Rectifier& operator=(const Rectifier&) = delete;

  // Computes the map for a source of width_px x height_px (the same size as the output).
  // kInvalidArgument for non-finite or non-positive focal lengths, a zero size or a rotation
  // that is not orthonormal; kCapacityExceeded if the map does not fit the storage.
  Status build(const RectifyParams& params);
  bool built() const { return width_px_ > 0; }
  std::uint32_t width_px() const { return width_px_; }
  std::uint32_t height_px() const { return height_px_; }
  // Output pixels whose source falls outside the image (they get `fill`).
  std::size_t outside_px() const { return outside_px_; }

  // dst(u, v) = bilinear src(map(u, v)); `fill` where the source is outside. kInvalidArgument
  // before build() or if src is not the built size; kBufferTooSmall if dst cannot hold it.
  // src and dst must not alias.
  Status apply(const GrayImageRef& src, GrayImageRef& dst, std::uint8_t fill = 0) const;

  const RemapEntry* map() const { return map_; }

 private:
  RemapEntry* map_;
  std::size_t capacity_px_;
  std::uint32_t width_px_ = 0;
  std::uint32_t height_px_ = 0;
  std::size_t outside_px_ = 0;
};

// A rectifier with its map inside the object (8 bytes a pixel): static storage.
template <std::size_t W, std::size_t H>
class StaticRectifier : public Rectifier {
 public:
  StaticRectifier() : Rectifier(storage_, W * H) {}

 private:
  RemapEntry storage_[W * H];
};

// Rectifies both eyes of `in` into `out` and copies stamp and sequence.
Status rectify_stereo(const Rectifier& left, const Rectifier& right, const StereoFrameRef& in,
                      StereoFrameRef& out, std::uint8_t fill = 0);

}  // namespace hybridloc::hal
