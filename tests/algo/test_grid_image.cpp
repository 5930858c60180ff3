#include "hybridloc/algo/grid_image.h"

#include <cmath>
#include <limits>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

NodeGrids g_grids;  // megabytes of pools: static storage
Map g_grid_map;

// Points of a straight wall from (x0, y) to (x1, y), every step_mm.
std::size_t wall_points(float x0, float x1, float y, float step_mm, Point2* out) {
  std::size_t n = 0;
  for (float x = x0; x <= x1 + 1e-3f; x += step_mm) out[n++] = Point2{x, y};
  return n;
}

// A 360° ring of `count` points at radius_mm around the node.
void ring(float radius_mm, std::size_t count, Point2* out) {
  for (std::size_t i = 0; i < count; ++i) {
    const double a = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(count);
    out[i] = Point2{static_cast<float>(radius_mm * std::cos(a)), static_cast<float>(radius_mm * std::sin(a))};
  }
}

}  // namespace

TEST_GROUP(GridImage){void setup() override{g_grids.clear();
g_grid_map.clear();
}
}
;

TEST(GridImage, OccupiedCellsAreTheCellsHoldingScanPoints) {
  // Two points share one 100 mm cell; a third is alone.
  const Point2 scan[3] = {{1010.0f, 20.0f}, {1090.0f, 80.0f}, {-2000.0f, 1500.0f}};
  CHECK(g_grids.build(0, Span<const Point2>(scan, 3)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  LONGS_EQUAL(2, v.occupied_count);
  CHECK(v.occupied_at(1050.0f, 50.0f));
  CHECK(v.occupied_at(-1999.0f, 1501.0f));
  CHECK_FALSE(v.occupied_at(1150.0f, 50.0f));  // the next cell along x
  CHECK_FALSE(v.occupied_at(0.0f, 0.0f));
  CHECK_FALSE(v.occupied_at(1.0e6f, 0.0f));  // outside the grid
  LONGS_EQUAL(3, v.point_count);
}

TEST(GridImage, GridCoversTheBoundingBoxPlusMargin) {
  const Point2 scan[2] = {{-1000.0f, -500.0f}, {3000.0f, 2000.0f}};
  CHECK(g_grids.build(0, Span<const Point2>(scan, 2)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  DOUBLES_EQUAL(-1000.0 - kGridMarginMm, v.origin_x_mm, 1e-3);
  DOUBLES_EQUAL(-500.0 - kGridMarginMm, v.origin_y_mm, 1e-3);
  LONGS_EQUAL(static_cast<long>(std::ceil((4000.0 + 2 * kGridMarginMm) / kGridCellMm)), v.width);
  LONGS_EQUAL(static_cast<long>(std::ceil((2500.0 + 2 * kGridMarginMm) / kGridCellMm)), v.height);
}

TEST(GridImage, PointsBeyondMaxRangeAreIgnoredAndCounted) {
  const Point2 scan[4] = {
      {1000.0f, 0.0f}, {kGridMaxRangeMm + 10.0f, 0.0f}, {0.0f, -kGridMaxRangeMm - 500.0f}, {0.0f, 2000.0f}};
  CHECK(g_grids.build(0, Span<const Point2>(scan, 4)) == Status::kOk);
  LONGS_EQUAL(2, g_grids.ignored_points());
  LONGS_EQUAL(2, g_grids.view(0).point_count);
  // A node whose every point is out of range has no layout.
  const Point2 far[1] = {{0.0f, kGridMaxRangeMm * 2.0f}};
  CHECK(g_grids.build(1, Span<const Point2>(far, 1)) == Status::kEmptyInput);
  LONGS_EQUAL(3, g_grids.ignored_points());
}

TEST(GridImage, OccupiedCellsAreNumberedOnceEach) {
  static Point2 scan[720];
  ring(4000.0f, 720, scan);
  CHECK(g_grids.build(0, Span<const Point2>(scan, 720)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  static bool seen[kMaxScanPoints];
  for (bool& s : seen) s = false;
  std::uint32_t found = 0;
  for (std::uint32_t iy = 0; iy < v.height; ++iy) {
    for (std::uint32_t ix = 0; ix < v.width; ++ix) {
      const float x = v.origin_x_mm + (static_cast<float>(ix) + 0.5f) * kGridCellMm;
      const float y = v.origin_y_mm + (static_cast<float>(iy) + 0.5f) * kGridCellMm;
      const std::int32_t k = v.occupied_index_at(x, y);
      CHECK_EQUAL(v.occupied_cell(static_cast<std::int32_t>(ix), static_cast<std::int32_t>(iy)), k >= 0);
      if (k < 0) continue;
      CHECK(static_cast<std::uint32_t>(k) < v.occupied_count);
      CHECK_FALSE(seen[k]);
      seen[k] = true;
      ++found;
    }
  }
  LONGS_EQUAL(v.occupied_count, found);
  CHECK(found > 200);  // a 25 m ring crosses a few hundred 100 mm cells
}

TEST(GridImage, NearestPointIsTheLayoutPointClosestToTheCellCentre) {
  static Point2 scan[300];
  Rng rng(7);
  for (Point2& p : scan) {
    p = Point2{static_cast<float>(rng.uniform(-3000.0, 3000.0)),
               static_cast<float>(rng.uniform(-2000.0, 2000.0))};
  }
  CHECK(g_grids.build(0, Span<const Point2>(scan, 300)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  for (int q = 0; q < 500; ++q) {
    const float x = static_cast<float>(rng.uniform(-3400.0, 3400.0));
    const float y = static_cast<float>(rng.uniform(-2400.0, 2400.0));
    const float cx = v.origin_x_mm + (std::floor((x - v.origin_x_mm) / kGridCellMm) + 0.5f) * kGridCellMm;
    const float cy = v.origin_y_mm + (std::floor((y - v.origin_y_mm) / kGridCellMm) + 0.5f) * kGridCellMm;
    double best = std::numeric_limits<double>::infinity();
    for (const Point2& p : scan) best = std::fmin(best, std::hypot(p.x_mm - cx, p.y_mm - cy));
    const GridPoint& g = v.nearest_point(x, y);
    DOUBLES_EQUAL(best, std::hypot(g.x_mm - cx, g.y_mm - cy), 1e-2);
  }
}

TEST(GridImage, CellsFarFromEveryPointHoldNoNearestPoint) {
  const Point2 scan[2] = {{0.0f, 0.0f}, {5000.0f, 0.0f}};
  CHECK(g_grids.build(0, Span<const Point2>(scan, 2)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  const GridPoint& mid = v.nearest_point(2500.0f, 0.0f);  // 2.5 m from both points
  CHECK(std::fabs(mid.x_mm) > 1.0e6f);
  const GridPoint& near = v.nearest_point(4700.0f, 30.0f);
  DOUBLES_EQUAL(5000.0, near.x_mm, 1e-3);
}

TEST(GridImage, WallPointsHaveNormalsCornersAndIsolatedPointsDoNot) {
  static Point2 scan[200];
  std::size_t n = wall_points(-2000.0f, 2000.0f, 1500.0f, 50.0f, scan);  // a wall along x
  const std::size_t wall_end = n;
  for (float y = 1450.0f; y >= 0.0f; y -= 50.0f) scan[n++] = Point2{2000.0f, y};  // a corner at (2000, 1500)
  const std::size_t lone = n;
  scan[n++] = Point2{-1000.0f, -2000.0f};  // an isolated return
  CHECK(g_grids.build(0, Span<const Point2>(scan, n)) == Status::kOk);
  const NodeGridView v = g_grids.view(0);
  const GridPoint& mid = v.points[wall_end / 2];
  DOUBLES_EQUAL(0.0, mid.nx, 1e-3);
  DOUBLES_EQUAL(1.0, std::fabs(mid.ny), 1e-3);
  const GridPoint& corner = v.points[wall_end - 1];  // (2000, 1500): two walls meet
  DOUBLES_EQUAL(0.0, std::hypot(corner.nx, corner.ny), 1e-6);
  const GridPoint& alone = v.points[lone];
  DOUBLES_EQUAL(0.0, std::hypot(alone.nx, alone.ny), 1e-6);
}

TEST(GridImage, BadBuildsAreRefused) {
  const Point2 good[1] = {{1000.0f, 0.0f}};
  CHECK(g_grids.build(1, Span<const Point2>(good, 1)) == Status::kOutOfRange);  // nodes are built in order
  CHECK(g_grids.build(0, Span<const Point2>()) == Status::kEmptyInput);
  const Point2 nan[1] = {{std::numeric_limits<float>::quiet_NaN(), 0.0f}};
  CHECK(g_grids.build(0, Span<const Point2>(nan, 1)) == Status::kNonFiniteInput);
  CHECK(g_grids.build(0, Span<const Point2>(good, 1)) == Status::kOk);
  LONGS_EQUAL(1, g_grids.node_count());
}

TEST(GridImage, PoolOverflowIsReportedAndCounted) {
  // An 11 m ring takes (22 m + margins)^2 of cells: far more than a home-scale node.
  static Point2 big[kMaxScanPoints];
  ring(11000.0f, kMaxScanPoints, big);
  std::size_t built = 0;
  Status s = Status::kOk;
  while (built < kMaxNodes) {
    s = g_grids.build(static_cast<std::uint16_t>(built), Span<const Point2>(big, kMaxScanPoints));
    if (s != Status::kOk) break;
    ++built;
  }
  CHECK(s == Status::kCapacityExceeded);
  CHECK(built >= 4);  // the pool holds several lab-scale nodes
  LONGS_EQUAL(1, g_grids.overflow_count());
  LONGS_EQUAL(built, g_grids.node_count());
}

TEST(GridImage, MapFinalizeReportsAPoolOverflow) {
  static Point2 big[kMaxScanPoints];
  ring(11000.0f, kMaxScanPoints, big);
  for (std::size_t i = 0; i < kMaxNodes; ++i) {
    CHECK(g_grid_map.add_node("big", Span<const Point2>(big, kMaxScanPoints)) == Status::kOk);
  }
  CHECK(g_grid_map.finalize() == Status::kCapacityExceeded);
  CHECK_FALSE(g_grid_map.finalized());
  LONGS_EQUAL(1, g_grid_map.grids().overflow_count());
}

TEST(GridImage, SixteenHomeScaleNodesFit) {
  // 16 nodes of an 8 m-radius 360° scan (720 points at 0.5°).
  static Point2 home[720];
  ring(8000.0f, 720, home);
  for (std::size_t i = 0; i < kMaxNodes; ++i) {
    CHECK(g_grid_map.add_node("home", Span<const Point2>(home, 720)) == Status::kOk);
  }
  CHECK(g_grid_map.finalize() == Status::kOk);
  LONGS_EQUAL(0, g_grid_map.grids().overflow_count());
  CHECK(kNodeGridsStaticBytes < 2u * 1024u * 1024u);  // README footprint: under 2 MiB
}
