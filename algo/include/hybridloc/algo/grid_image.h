// Precomputed grid images of every node's spatial layout scan, used by the
// fine-pose particle filter (docs/fine_pose.md).
//
// For each node, in the node frame {N}:
//  - the paper's binary grid image (eq. 8-9): kGridCellMm cells, a cell is occupied
//    when a layout point falls in it; with a rank table, so that occupied cells can
//    be numbered 0 .. occupied_count-1 (used to count each overlapping cell once);
//  - the layout points themselves with a unit normal each (zero when the point's
//    neighbourhood is not a line: a corner, clutter, an isolated return);
//  - a nearest-point field on the same cells, each holding the index of the layout
//    point nearest to the cell centre, or "none" beyond kFieldRadiusMm. Distances are
//    then computed exactly from that point (point-to-line when it has a normal), so the
//    cells can be coarse without limiting accuracy.
// The grid covers the bounding box of the kept points plus kGridMarginMm; points farther
// than kGridMaxRangeMm from the node are ignored and counted. All storage is a fixed pool
// shared by the nodes (config.h); a node that does not fit gives kCapacityExceeded.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// Normals: principal axis of the layout points within this radius; a point is a line
// point when it has at least kNormalMinNeighbours neighbours and the smaller eigenvalue
// is below kNormalMaxFlatness times the larger one.
inline constexpr float kNormalRadiusMm = 200.0f;
inline constexpr std::size_t kNormalMinNeighbours = 3;
inline constexpr float kNormalMaxFlatness = 0.05f;
// A query up to this far along a line point's line still measures its distance to the
// line (the nearest point of a cell centre can sit a cell away from the query).
inline constexpr float kLineSlackMm = 150.0f;

// A layout point (node frame, mm) and its unit normal, (0, 0) when it has none.
// Distance of a query q to the layout through this point: d² = max((n·(q-p))², |q-p|² - slack2),
// i.e. point-to-line near a line point and point-to-point elsewhere.
struct GridPoint {
  float x_mm = 0.0f;
  float y_mm = 0.0f;
  float nx = 0.0f;
  float ny = 0.0f;
  float slack2_mm2 = 0.0f;  // kLineSlackMm² for a line point, 0 otherwise
};

// Read-only view of one node's images. Cell (ix, iy) covers
// [origin_x_mm + ix * kGridCellMm, + kGridCellMm) x [origin_y_mm + iy * kGridCellMm, ...).
struct NodeGridView {
  float origin_x_mm = 0.0f;
  float origin_y_mm = 0.0f;
  std::uint32_t width = 0;              // cells along x
  std::uint32_t height = 0;             // cells along y
  const std::uint64_t* bits = nullptr;  // cell index iy * width + ix -> bit (index & 63) of word index / 64
  const std::uint16_t* rank = nullptr;  // per word: occupied cells in the node's earlier words
  std::uint32_t occupied_count = 0;
  const std::uint16_t* nearest = nullptr;  // per cell, row-major: index into points
  const GridPoint* points = nullptr;       // point_count points, then a far sentinel (index point_count)
  std::uint32_t point_count = 0;

  bool occupied_cell(std::int32_t ix, std::int32_t iy) const;
  // Is the cell containing (x_mm, y_mm) occupied? False outside the grid.
  bool occupied_at(float x_mm, float y_mm) const;
  // Number 0 .. occupied_count-1 of the occupied cell containing the point, or -1.
  std::int32_t occupied_index_at(float x_mm, float y_mm) const;
  // The layout point nearest to the centre of the cell containing (x_mm, y_mm)
  // (clamped to the grid); the far sentinel when none lies within kFieldRadiusMm.
  const GridPoint& nearest_point(float x_mm, float y_mm) const;
};

// Owned by Map; built by Map::finalize() for every node. Several megabytes of
// pools: lives in static storage (inside Map).
class NodeGrids {
 public:
  void clear();
  // Rasterizes node `node`'s layout scan (node frame, mm). Nodes are built in order
  // 0, 1, ...: another index gives kOutOfRange. kEmptyInput when no point is kept,
  // kNonFiniteInput for NaN, kCapacityExceeded (counted) when the pools are full.
  Status build(std::uint16_t node, Span<const Point2> scan_mm);

  std::size_t node_count() const { return count_; }
  // Requires node < node_count().
  NodeGridView view(std::size_t node) const;
  // Layout points ignored because they are beyond kGridMaxRangeMm, over all builds since clear().
  std::uint32_t ignored_points() const { return ignored_points_; }
  // build() calls refused because a pool was full, since clear().
  std::uint32_t overflow_count() const { return overflow_count_; }
  std::size_t cells_used() const { return words_used_ * 64; }

 private:
  struct Entry {
    float origin_x_mm = 0.0f;
    float origin_y_mm = 0.0f;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::uint32_t first_word = 0;
    std::uint32_t first_point = 0;
    std::uint32_t point_count = 0;
    std::uint32_t occupied_count = 0;
  };

  void compute_normals(GridPoint* points, std::uint32_t count);
  void fill_field(const Entry& e);
  // Sets the occupancy bits of e's cells from its points pts[0, e.point_count) and the rank
  // table of its words; returns the number of occupied cells.
  std::uint32_t rasterize(const Entry& e, const GridPoint* pts, std::size_t words);

  Entry entries_[kMaxNodes];
  std::size_t count_ = 0;
  std::size_t words_used_ = 0;
  std::size_t points_used_ = 0;
  std::uint32_t ignored_points_ = 0;
  std::uint32_t overflow_count_ = 0;
  std::uint64_t bits_[kGridPoolWords];
  std::uint16_t rank_[kGridPoolWords];
  std::uint16_t nearest_[kGridPoolWords * 64];  // a node's cells start at 64 x its first word
  GridPoint points_[kGridPointPool];
};

// Static footprint of the grid images (part of every Map).
inline constexpr std::size_t kNodeGridsStaticBytes = sizeof(NodeGrids);

}  // namespace hybridloc::algo
