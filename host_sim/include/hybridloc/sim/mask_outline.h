// Outlines of a binary image mask as simple polygons, as a person draws them around an object in a
// picture: each 4-connected part of the mask (diagonal-only contacts broken first, holes filled) traced
// along its pixel borders, then simplified (Douglas-Peucker, one-sided: the outline never leaves the
// part) to within tolerance_px of the border,
// parts smaller than min_pixels skipped. Image coordinates: pixel (x, y) has its centre at (x, y) and
// covers [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]. Used by label_truth.h. Host code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hybridloc::sim {

struct PixelPoint {
  double x_px = 0.0;
  double y_px = 0.0;
};
using PixelPolygon = std::vector<PixelPoint>;

struct OutlineOptions {
  double tolerance_px = 1.5;       // how far the simplified outline may stray from the pixel border
  std::size_t min_pixels = 16;     // smaller parts are specks: not outlined
  std::size_t max_vertices = 256;  // the labels file's limit (the tolerance grows until it fits)
};

struct OutlineStats {
  std::size_t parts = 0;       // outlined
  std::size_t specks = 0;      // parts skipped as smaller than min_pixels
  std::size_t holes = 0;       // parts with holes (filled: the outline is the outer border)
  std::size_t not_simple = 0;  // parts skipped as their outline could not be kept simple
};

// mask: width * height bytes, row after row, non-zero = in. stats (optional) is added to.
std::vector<PixelPolygon> outline_mask(const std::vector<std::uint8_t>& mask, int width, int height,
                                       const OutlineOptions& options, OutlineStats* stats = nullptr);

// True when no two edges of the closed polygon meet except neighbours at their shared vertex (and it
// has at least 3 vertices).
bool polygon_is_simple(const PixelPolygon& polygon);

// Even-odd rule: (x, y) inside the closed polygon.
bool polygon_contains(const PixelPolygon& polygon, double x_px, double y_px);

}  // namespace hybridloc::sim
