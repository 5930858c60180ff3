// compute_node_regions (node_regions.h): a 50 mm raster of the map frame; per node the inside of its
// scan polygon (scan-line fill) and the clearance of every inside cell to the polygon's edge (a
// chamfer distance transform of the union of all scans' insides); each cell goes to the node reachable by
// the widest free path (a priority flood, node_regions.h).
#include "node_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace hybridloc::mapping::detail {
namespace {

struct Raster {
  double x0 = 0.0, y0 = 0.0;
  int w = 0, h = 0;
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x;
  }
  bool cell_of(double xm, double ym, int* x, int* y) const {
    *x = static_cast<int>(std::floor((xm - x0) / kRegionCellMm));
    *y = static_cast<int>(std::floor((ym - y0) / kRegionCellMm));
    return *x >= 0 && *y >= 0 && *x < w && *y < h;
  }
};

// The scan as a polygon around the node point: its points by bearing, in the map frame.
std::vector<algo::Point2> scan_polygon(const algo::Pose2& node_in_map,
                                       const std::vector<algo::Point2>& scan) {
  std::vector<algo::Point2> pts = scan;
  std::sort(pts.begin(), pts.end(), [](const algo::Point2& a, const algo::Point2& b) {
    return std::atan2(a.y_mm, a.x_mm) < std::atan2(b.y_mm, b.x_mm);
  });
  for (algo::Point2& p : pts) p = algo::transform(node_in_map, p);
  return pts;
}

// Even-odd fill of the polygon at cell centres.
void fill(const Raster& r, const std::vector<algo::Point2>& poly, std::vector<char>* inside) {
  inside->assign(static_cast<std::size_t>(r.w) * static_cast<std::size_t>(r.h), 0);
  if (poly.size() < 3) return;
  std::vector<double> xs;
  for (int y = 0; y < r.h; ++y) {
    const double yc = r.y0 + (y + 0.5) * kRegionCellMm;
    xs.clear();
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const double ya = poly[j].y_mm, yb = poly[i].y_mm;
      if ((ya <= yc) == (yb <= yc)) continue;
      xs.push_back(poly[j].x_mm + (yc - ya) / (yb - ya) * (poly[i].x_mm - poly[j].x_mm));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int xa = std::max(0, static_cast<int>(std::ceil((xs[k] - r.x0) / kRegionCellMm - 0.5)));
      const int xb =
          std::min(r.w - 1, static_cast<int>(std::floor((xs[k + 1] - r.x0) / kRegionCellMm - 0.5)));
      for (int x = xa; x <= xb; ++x) (*inside)[r.index(x, y)] = 1;
    }
  }
}

// Chamfer (3-4) distance of every inside cell to the nearest outside cell, in mm.
void clearance(const Raster& r, const std::vector<char>& inside, std::vector<float>* dist) {
  const float inf = std::numeric_limits<float>::max() / 4;
  dist->assign(inside.size(), 0.0f);
  for (std::size_t i = 0; i < inside.size(); ++i) (*dist)[i] = inside[i] ? inf : 0.0f;
  auto at = [&](int x, int y) {
    return (x < 0 || y < 0 || x >= r.w || y >= r.h) ? 0.0f : (*dist)[r.index(x, y)];
  };
  for (int y = 0; y < r.h; ++y) {
    for (int x = 0; x < r.w; ++x) {
      float& d = (*dist)[r.index(x, y)];
      if (d == 0.0f) continue;
      d = std::min({d, at(x - 1, y) + 3, at(x, y - 1) + 3, at(x - 1, y - 1) + 4, at(x + 1, y - 1) + 4});
    }
  }
  for (int y = r.h - 1; y >= 0; --y) {
    for (int x = r.w - 1; x >= 0; --x) {
      float& d = (*dist)[r.index(x, y)];
      if (d == 0.0f) continue;
      d = std::min({d, at(x + 1, y) + 3, at(x, y + 1) + 3, at(x + 1, y + 1) + 4, at(x - 1, y + 1) + 4});
    }
  }
  for (float& d : *dist) d *= static_cast<float>(kRegionCellMm / 3.0);
}

}  // namespace

NodeRegions compute_node_regions(const std::vector<algo::Pose2>& node_in_map,
                                 const std::vector<PlacedScan>& scans) {
  const std::size_t n = node_in_map.size();
  NodeRegions out;
  out.region_mm.assign(n, {});
  out.shared_mm.assign(n, std::vector<double>(n, 0.0));
  std::vector<std::vector<algo::Point2>> polys;
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  for (const algo::Pose2& p : node_in_map) grow(p.x_mm, p.y_mm);
  for (const PlacedScan& s : scans) {
    if (s.points_mm == nullptr || s.points_mm->size() < 3) continue;
    polys.push_back(scan_polygon(s.pose_in_map, *s.points_mm));
    for (const algo::Point2& p : polys.back()) grow(p.x_mm, p.y_mm);
  }
  if (n == 0) return out;
  Raster r;
  r.x0 = x0 - 2 * kRegionCellMm;
  r.y0 = y0 - 2 * kRegionCellMm;
  r.w = static_cast<int>(std::ceil((x1 - r.x0) / kRegionCellMm)) + 2;
  r.h = static_cast<int>(std::ceil((y1 - r.y0) / kRegionCellMm)) + 2;
  const std::size_t cells = static_cast<std::size_t>(r.w) * static_cast<std::size_t>(r.h);
  // Free space: inside some scan polygon; its clearance to the unseen or occupied.
  std::vector<char> free_space(cells, 0), inside;
  for (const auto& poly : polys) {
    fill(r, poly, &inside);
    for (std::size_t c = 0; c < cells; ++c) free_space[c] |= inside[c];
  }
  std::vector<float> clear;
  clearance(r, free_space, &clear);

  // Widest-path flood from the node points (a priority flood: the largest bottleneck first, then the
  // shortest path).
  struct Item {
    float bottleneck;
    float dist_mm;
    std::size_t cell;
    int node;
    bool operator<(const Item& o) const {
      return bottleneck != o.bottleneck ? bottleneck < o.bottleneck : dist_mm > o.dist_mm;
    }
  };
  const float open = static_cast<float>(kRegionOpenClearanceMm);
  std::vector<int> owner(cells, -1);
  std::priority_queue<Item> queue;
  for (std::size_t i = 0; i < n; ++i) {
    int x, y;
    if (!r.cell_of(node_in_map[i].x_mm, node_in_map[i].y_mm, &x, &y)) continue;
    const std::size_t c = r.index(x, y);
    queue.push(Item{open, 0.0f, c, static_cast<int>(i)});
  }
  const float diag = static_cast<float>(kRegionCellMm * std::sqrt(2.0));
  while (!queue.empty()) {
    const Item it = queue.top();
    queue.pop();
    if (owner[it.cell] >= 0) continue;
    owner[it.cell] = it.node;
    const int cx = static_cast<int>(it.cell % static_cast<std::size_t>(r.w));
    const int cy = static_cast<int>(it.cell / static_cast<std::size_t>(r.w));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= r.w || ny >= r.h) continue;
        const std::size_t m = r.index(nx, ny);
        if (owner[m] >= 0 || clear[m] <= 0.0f) continue;
        const float step = (dx != 0 && dy != 0) ? diag : static_cast<float>(kRegionCellMm);
        queue.push(Item{std::min(it.bottleneck, std::min(open, clear[m])), it.dist_mm + step, m, it.node});
      }
    }
  }
  // Free boundary shared by two nodes' places.
  for (int y = 0; y < r.h; ++y) {
    for (int x = 0; x < r.w; ++x) {
      const int a = owner[r.index(x, y)];
      if (a < 0) continue;
      for (const auto& [dx, dy] : {std::pair<int, int>{1, 0}, std::pair<int, int>{0, 1}}) {
        if (x + dx >= r.w || y + dy >= r.h) continue;
        const int b = owner[r.index(x + dx, y + dy)];
        if (b < 0 || b == a) continue;
        out.shared_mm[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] += kRegionCellMm;
        out.shared_mm[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] += kRegionCellMm;
      }
    }
  }
  // Star polygon of each node's places around its node point: out to the last own cell before a
  // cell of another node (unseen and occupied cells in between are crossed).
  const double reach = std::hypot(x1 - x0, y1 - y0) + kRegionCellMm;
  const double step = kRegionCellMm / 2.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < kRegionRays; ++k) {
      const double a = 2.0 * algo::kPi * static_cast<double>(k) / kRegionRays;
      const double ca = std::cos(a), sa = std::sin(a);
      double last = 0.0;
      for (double d = 0.0; d <= reach; d += step) {
        const algo::Point2 q = algo::transform(
            node_in_map[i], algo::Point2{static_cast<float>(d * ca), static_cast<float>(d * sa)});
        int x, y;
        if (!r.cell_of(q.x_mm, q.y_mm, &x, &y)) break;
        const int o = owner[r.index(x, y)];
        if (o == static_cast<int>(i)) last = d;
        if (o >= 0 && o != static_cast<int>(i)) break;
      }
      const double rad = std::max(last + step, kRegionMinRadiusMm);
      out.region_mm[i].push_back(algo::Point2{static_cast<float>(rad * ca), static_cast<float>(rad * sa)});
    }
  }
  return out;
}

}  // namespace hybridloc::mapping::detail
