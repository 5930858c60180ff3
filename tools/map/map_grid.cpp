// `hybridloc-map export-grid --out PREFIX`: a ROS map_server occupancy grid (PREFIX.pgm,
// PREFIX.yaml) of the node scans placed by their node poses in the map frame. A cell is
// occupied where a scan point falls, free where a ray from its node to one of its points
// passes, unknown elsewhere. Called by map_tool.cpp.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "hybridloc/algo/geometry.h"
#include "map_tool.h"

namespace hybridloc::tools {
namespace {

// PGM values, the map_server convention (negate 0: probability = (255 - value) / 255).
constexpr std::uint8_t kOccupied = 0;
constexpr std::uint8_t kFree = 254;
constexpr std::uint8_t kUnknown = 205;
constexpr double kGridMarginMm = 500.0;
constexpr std::size_t kMaxGridCells = 64u * 1024u * 1024u;

struct Grid {
  double x0_mm = 0.0, y0_mm = 0.0, cell_mm = 50.0;
  long width = 0, height = 0;
  std::vector<std::uint8_t> cells;  // row 0 is the lowest y (map frame), as map_server's origin

  bool cell_of(double x_mm, double y_mm, long* ix, long* iy) const {
    *ix = static_cast<long>(std::floor((x_mm - x0_mm) / cell_mm));
    *iy = static_cast<long>(std::floor((y_mm - y0_mm) / cell_mm));
    return *ix >= 0 && *iy >= 0 && *ix < width && *iy < height;
  }
  std::uint8_t& at(long ix, long iy) { return cells[static_cast<std::size_t>(iy * width + ix)]; }
};

// Marks the cells from (ax, ay) to (bx, by) free, the end cell excluded (Bresenham).
void trace_free(Grid* g, long ax, long ay, long bx, long by) {
  const long dx = std::labs(bx - ax), dy = -std::labs(by - ay);
  const long sx = ax < bx ? 1 : -1, sy = ay < by ? 1 : -1;
  long e = dx + dy;
  while (ax != bx || ay != by) {
    if (g->at(ax, ay) != kOccupied) g->at(ax, ay) = kFree;
    const long e2 = 2 * e;
    if (e2 >= dy) {
      e += dy;
      ax += sx;
    }
    if (e2 <= dx) {
      e += dx;
      ay += sy;
    }
  }
}

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

int export_grid_command(const LoadedMap& m, const std::string& prefix, double resolution_m, std::FILE* out,
                        std::FILE* err) {
  const algo::Map& map = *m.map;
  Grid g;
  g.cell_mm = resolution_m * 1000.0;
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](const algo::Point2& p) {
    x0 = std::min(x0, static_cast<double>(p.x_mm));
    y0 = std::min(y0, static_cast<double>(p.y_mm));
    x1 = std::max(x1, static_cast<double>(p.x_mm));
    y1 = std::max(y1, static_cast<double>(p.y_mm));
  };
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    grow(algo::transform(node.pose_in_map, algo::Point2{}));
    for (const algo::Point2& p : node.scan_mm) grow(algo::transform(node.pose_in_map, p));
  }
  // The origin on a whole multiple of the cell size, so cells line up with round coordinates.
  g.x0_mm = std::floor((x0 - kGridMarginMm) / g.cell_mm) * g.cell_mm;
  g.y0_mm = std::floor((y0 - kGridMarginMm) / g.cell_mm) * g.cell_mm;
  const double w = std::ceil((x1 + kGridMarginMm - g.x0_mm) / g.cell_mm);
  const double h = std::ceil((y1 + kGridMarginMm - g.y0_mm) / g.cell_mm);
  if (!(w * h <= static_cast<double>(kMaxGridCells))) {
    std::fprintf(err,
                 "hybridloc-map export-grid: %.0f x %.0f cells at %.3f m is too big (at most %zu cells): "
                 "choose a coarser --resolution\n",
                 w, h, resolution_m, kMaxGridCells);
    return kMapUsage;
  }
  g.width = static_cast<long>(w);
  g.height = static_cast<long>(h);
  g.cells.assign(static_cast<std::size_t>(g.width * g.height), kUnknown);

  // Rays first, then the points: an occupied cell stays occupied whatever ray crosses it.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t n = 0; n < map.node_count(); ++n) {
      const algo::MapNode& node = map.node(n);
      long nx = 0, ny = 0;
      (void)g.cell_of(node.pose_in_map.x_mm, node.pose_in_map.y_mm, &nx, &ny);  // inside by construction
      for (const algo::Point2& p : node.scan_mm) {
        const algo::Point2 q = algo::transform(node.pose_in_map, p);
        long px = 0, py = 0;
        if (!g.cell_of(q.x_mm, q.y_mm, &px, &py)) continue;
        if (pass == 0) {
          trace_free(&g, nx, ny, px, py);
        } else {
          g.at(px, py) = kOccupied;
        }
      }
    }
  }
  std::size_t occupied = 0, free_cells = 0;
  for (std::uint8_t c : g.cells) {
    occupied += c == kOccupied;
    free_cells += c == kFree;
  }

  std::ostringstream pgm;
  pgm << "P5\n# hybridloc-map export-grid, " << resolution_m << " m/cell\n"
      << g.width << ' ' << g.height << "\n255\n";
  std::string bytes = pgm.str();
  for (long iy = g.height - 1; iy >= 0; --iy) {  // PGM rows top down: highest y first
    bytes.append(reinterpret_cast<const char*>(&g.cells[static_cast<std::size_t>(iy * g.width)]),
                 static_cast<std::size_t>(g.width));
  }
  std::ostringstream yaml;
  yaml.setf(std::ios::fixed);
  yaml.precision(3);
  yaml << "image: " << base_name(prefix) << ".pgm\n"
       << "mode: trinary\n"
       << "resolution: " << resolution_m << "\n"
       << "origin: [" << g.x0_mm / 1000.0 << ", " << g.y0_mm / 1000.0 << ", 0.0]\n"
       << "negate: 0\n"
       << "occupied_thresh: 0.65\n"
       << "free_thresh: 0.196\n";
  std::string error;
  const std::string yaml_text = yaml.str();
  if (!write_file_bytes(prefix + ".pgm", bytes.data(), bytes.size(), &error) ||
      !write_file_bytes(prefix + ".yaml", yaml_text.data(), yaml_text.size(), &error)) {
    std::fprintf(err, "hybridloc-map export-grid: %s\n", error.c_str());
    return kMapFileError;
  }
  std::fprintf(out,
               "wrote %s.pgm and %s.yaml: %ld x %ld cells at %.3f m, origin (%.3f, %.3f) m, %zu occupied, "
               "%zu free\n",
               prefix.c_str(), prefix.c_str(), g.width, g.height, resolution_m, g.x0_mm / 1000.0,
               g.y0_mm / 1000.0, occupied, free_cells);
  return kMapOk;
}

}  // namespace hybridloc::tools
