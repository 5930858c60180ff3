// outline_mask (mask_outline.h): saddles broken, 4-connected parts labelled, holes filled, the outer
// border traced along pixel edges (the part on the right), Douglas-Peucker simplification, simplicity
// check.
#include "hybridloc/sim/mask_outline.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace hybridloc::sim {
namespace {

struct Bits {
  int w = 0, h = 0;
  std::vector<std::uint8_t> v;
  bool at(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h && v[index(x, y)] != 0; }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  }
};

// In every 2x2 block whose two pixels in the mask touch only diagonally, the upper one is taken out
// (again until there is none): a traced border then never touches itself at a corner.
void break_saddles(Bits* m) {
  bool changed = true;
  while (changed) {
    changed = false;
    for (int y = 0; y + 1 < m->h; ++y) {
      for (int x = 0; x + 1 < m->w; ++x) {
        const bool a = m->at(x, y), b = m->at(x + 1, y), c = m->at(x, y + 1), d = m->at(x + 1, y + 1);
        if (a && d && !b && !c) {
          m->v[m->index(x, y)] = 0;
          changed = true;
        } else if (b && c && !a && !d) {
          m->v[m->index(x + 1, y)] = 0;
          changed = true;
        }
      }
    }
  }
}

constexpr int kDx[4] = {1, 0, -1, 0};  // east, south, west, north: turning right is +1
constexpr int kDy[4] = {0, 1, 0, -1};

// Flood fill (4-connected) of the cells equal to `from` reachable from (x, y), set to `to`; returns
// how many. Also widens the box [x0, x1] x [y0, y1] when given.
std::size_t flood(Bits* m, int x, int y, std::uint8_t from, std::uint8_t to, int box[4] = nullptr) {
  std::size_t n = 0;
  std::deque<std::pair<int, int>> queue{{x, y}};
  m->v[m->index(x, y)] = to;
  while (!queue.empty()) {
    const auto [cx, cy] = queue.front();
    queue.pop_front();
    ++n;
    if (box != nullptr) {
      box[0] = std::min(box[0], cx), box[1] = std::max(box[1], cx);
      box[2] = std::min(box[2], cy), box[3] = std::max(box[3], cy);
    }
    for (int d = 0; d < 4; ++d) {
      const int nx = cx + kDx[d], ny = cy + kDy[d];
      if (nx < 0 || ny < 0 || nx >= m->w || ny >= m->h || m->v[m->index(nx, ny)] != from) continue;
      m->v[m->index(nx, ny)] = to;
      queue.emplace_back(nx, ny);
    }
  }
  return n;
}

// The part (cells == 2 of *m inside box) with its holes filled, on a grid with a free border of one cell.
Bits filled_part(const Bits& m, const int box[4], bool* had_holes) {
  Bits f;
  f.w = box[1] - box[0] + 3;
  f.h = box[3] - box[2] + 3;
  f.v.assign(static_cast<std::size_t>(f.w) * static_cast<std::size_t>(f.h), 0);
  for (int y = box[2]; y <= box[3]; ++y) {
    for (int x = box[0]; x <= box[1]; ++x) {
      if (m.v[m.index(x, y)] == 2) f.v[f.index(x - box[0] + 1, y - box[2] + 1)] = 1;
    }
  }
  flood(&f, 0, 0, 0, 2);  // the outside
  *had_holes = false;
  for (std::uint8_t& c : f.v) {
    *had_holes = *had_holes || c == 0;
    c = c == 2 ? 0 : 1;
  }
  return f;
}

// The border of the filled part f (no holes, no saddles), corner after corner, in f's corner
// coordinates (corner (x, y) is the top-left corner of cell (x, y)); clockwise on screen.
std::vector<std::pair<int, int>> trace(const Bits& f) {
  int sx = 0, sy = 0;
  while (!f.at(sx, sy)) {
    if (++sx == f.w) sx = 0, ++sy;
  }
  std::vector<std::pair<int, int>> corners{{sx, sy}};
  int cx = sx, cy = sy, d = 0;
  for (;;) {
    cx += kDx[d];
    cy += kDy[d];
    const int rx = -kDy[d], ry = kDx[d];
    const bool ahead_right = f.at(cx + (kDx[d] + rx - 1) / 2, cy + (kDy[d] + ry - 1) / 2);
    const bool ahead_left = f.at(cx + (kDx[d] - rx - 1) / 2, cy + (kDy[d] - ry - 1) / 2);
    const int next = !ahead_right ? (d + 1) % 4 : ahead_left ? (d + 3) % 4 : d;
    if (cx == sx && cy == sy) break;  // back at the start (heading east again)
    if (next != d) corners.emplace_back(cx, cy);
    d = next;
  }
  return corners;
}

double segment_distance(const PixelPoint& p, const PixelPoint& a, const PixelPoint& b) {
  const double ex = b.x_px - a.x_px, ey = b.y_px - a.y_px, len2 = ex * ex + ey * ey;
  double t = len2 > 0.0 ? ((p.x_px - a.x_px) * ex + (p.y_px - a.y_px) * ey) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x_px - a.x_px - t * ex, p.y_px - a.y_px - t * ey);
}

double cross(const PixelPoint& o, const PixelPoint& a, const PixelPoint& b) {
  return (a.x_px - o.x_px) * (b.y_px - o.y_px) - (a.y_px - o.y_px) * (b.x_px - o.x_px);
}

// Douglas-Peucker of the closed ring (clockwise on screen, the part on the right), one-sided: a chord
// replaces a chain only when the chain's vertices are within tolerance_px of it and none lies on its
// inner side (the chord never leaves the part: the outline stays inside the pixel border, as a careful
// person draws). The first vertex and the one farthest from it anchor two chains.
PixelPolygon simplify(const PixelPolygon& ring, double tolerance_px) {
  const std::size_t n = ring.size();
  if (n < 4 || tolerance_px <= 0.0) return ring;
  std::size_t far = 0;
  double far_d = -1.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = std::hypot(ring[i].x_px - ring[0].x_px, ring[i].y_px - ring[0].y_px);
    if (d > far_d) far_d = d, far = i;
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> chains{{0, far}, {far, n}};  // n: vertex 0 again
  while (!chains.empty()) {
    const auto [a, b] = chains.back();
    chains.pop_back();
    const PixelPoint& pa = ring[a];
    const PixelPoint& pb = ring[b % n];
    double worst = tolerance_px, inner = 0.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double side = cross(pa, pb, ring[i]);  // > 0: inside the part, the chord would cut outside
      if (side > inner) inner = side, at = i;
      if (inner > 0.0) continue;
      const double d = segment_distance(ring[i], pa, pb);
      if (d > worst) worst = d, at = i;
    }
    if (at != a) {
      keep[at] = 1;
      chains.emplace_back(a, at);
      chains.emplace_back(at, b);
    }
  }
  PixelPolygon out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(ring[i]);
  }
  return out;
}

bool on_segment(const PixelPoint& p, const PixelPoint& a, const PixelPoint& b) {
  return std::min(a.x_px, b.x_px) <= p.x_px && p.x_px <= std::max(a.x_px, b.x_px) &&
         std::min(a.y_px, b.y_px) <= p.y_px && p.y_px <= std::max(a.y_px, b.y_px);
}

bool segments_meet(const PixelPoint& a, const PixelPoint& b, const PixelPoint& c, const PixelPoint& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && on_segment(a, c, d)) || (d2 == 0 && on_segment(b, c, d)) ||
         (d3 == 0 && on_segment(c, a, b)) || (d4 == 0 && on_segment(d, a, b));
}

// The simplified outline of one filled part (offset: f's cell (0, 0) in the image), empty when it
// cannot be kept simple within the vertex limit.
PixelPolygon outline_part(const Bits& f, int off_x, int off_y, const OutlineOptions& options) {
  PixelPolygon ring;
  for (const auto& [cx, cy] : trace(f)) ring.push_back(PixelPoint{off_x + cx - 0.5, off_y + cy - 0.5});
  double tolerance = options.tolerance_px;
  PixelPolygon p = simplify(ring, tolerance);
  while (p.size() > options.max_vertices) p = simplify(ring, tolerance *= 1.5);
  // A simplification that crosses itself: a smaller tolerance (down to the traced border).
  for (int k = 0; !polygon_is_simple(p) && k < 4; ++k) {
    tolerance *= 0.5;
    p = k < 3 ? simplify(ring, tolerance) : ring;
  }
  if (p.size() > options.max_vertices || !polygon_is_simple(p)) return {};
  return p;
}

}  // namespace

std::vector<PixelPolygon> outline_mask(const std::vector<std::uint8_t>& mask, int width, int height,
                                       const OutlineOptions& options, OutlineStats* stats) {
  OutlineStats local;
  OutlineStats& st = stats != nullptr ? *stats : local;
  std::vector<PixelPolygon> out;
  if (width <= 0 || height <= 0 || mask.size() < static_cast<std::size_t>(width) * height) return out;
  Bits m{width, height, std::vector<std::uint8_t>(mask.begin(), mask.begin() + width * height)};
  for (std::uint8_t& c : m.v) c = c != 0 ? 1 : 0;
  break_saddles(&m);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (m.v[m.index(x, y)] != 1) continue;
      int box[4] = {x, x, y, y};
      const std::size_t pixels = flood(&m, x, y, 1, 2, box);  // this part: 2
      if (pixels >= options.min_pixels) {
        bool holes = false;
        const Bits f = filled_part(m, box, &holes);
        st.holes += holes ? 1 : 0;
        PixelPolygon p = outline_part(f, box[0] - 1, box[2] - 1, options);
        if (p.empty()) {
          ++st.not_simple;
        } else {
          ++st.parts;
          out.push_back(std::move(p));
        }
      } else {
        ++st.specks;
      }
      flood(&m, x, y, 2, 3);  // done: 3
    }
  }
  return out;
}

bool polygon_is_simple(const PixelPolygon& p) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  double area2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const PixelPoint &a = p[i], &b = p[(i + 1) % n];
    area2 += a.x_px * b.y_px - b.x_px * a.y_px;
    if (a.x_px == b.x_px && a.y_px == b.y_px) return false;
  }
  if (std::fabs(area2) < 1e-9) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const PixelPoint &a = p[i], &b = p[(i + 1) % n], &c = p[(i + 2) % n];
    // Neighbours share a vertex only: not doubling back on the same line.
    if (cross(a, b, c) == 0.0 &&
        (b.x_px - a.x_px) * (c.x_px - b.x_px) + (b.y_px - a.y_px) * (c.y_px - b.y_px) < 0)
      return false;
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // neighbours across the wrap
      if (segments_meet(a, b, p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

bool polygon_contains(const PixelPolygon& p, double x_px, double y_px) {
  bool inside = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const PixelPoint &a = p[i], &b = p[j];
    if ((a.y_px > y_px) != (b.y_px > y_px) &&
        x_px < (b.x_px - a.x_px) * (y_px - a.y_px) / (b.y_px - a.y_px) + a.x_px)
      inside = !inside;
  }
  return inside;
}

}  // namespace hybridloc::sim
