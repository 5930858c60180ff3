#include "hybridloc/algo/grid_image.h"

#include <cmath>

namespace hybridloc::algo {

namespace {

constexpr float kSentinelMm = 1.0e7f;  // the "none" point: far from anything a scan can reach

std::uint32_t cells_for(float extent_mm) {
  const std::uint32_t n = static_cast<std::uint32_t>(std::ceil(extent_mm / kGridCellMm));
  return n < 1 ? 1 : n;
}

float squared(float v) {
  return v * v;
}

// Beyond kGridMaxRangeMm from the node: not part of its grid image.
bool out_of_range(const Point2& p) {
  return squared(p.x_mm) + squared(p.y_mm) > squared(kGridMaxRangeMm);
}

// The points within range: how many, how many are not, and their bounding box (0 when none).
struct KeptPoints {
  std::uint32_t kept = 0;
  std::uint32_t ignored = 0;
  float min_x_mm = 0.0f, min_y_mm = 0.0f, max_x_mm = 0.0f, max_y_mm = 0.0f;
};

KeptPoints kept_points(Span<const Point2> scan_mm) {
  KeptPoints b;
  for (const Point2& p : scan_mm) {
    if (out_of_range(p)) {
      ++b.ignored;
      continue;
    }
    if (b.kept == 0) {
      b.min_x_mm = b.max_x_mm = p.x_mm;
      b.min_y_mm = b.max_y_mm = p.y_mm;
    } else {
      b.min_x_mm = p.x_mm < b.min_x_mm ? p.x_mm : b.min_x_mm;
      b.max_x_mm = p.x_mm > b.max_x_mm ? p.x_mm : b.max_x_mm;
      b.min_y_mm = p.y_mm < b.min_y_mm ? p.y_mm : b.min_y_mm;
      b.max_y_mm = p.y_mm > b.max_y_mm ? p.y_mm : b.max_y_mm;
    }
    ++b.kept;
  }
  return b;
}

// The kept points of the scan into pts[0, kept), then the sentinel at pts[kept].
void copy_kept_points(Span<const Point2> scan_mm, GridPoint* pts, std::uint32_t kept) {
  std::uint32_t k = 0;
  for (const Point2& p : scan_mm) {
    if (out_of_range(p)) continue;
    pts[k++] = GridPoint{p.x_mm, p.y_mm, 0.0f, 0.0f, 0.0f};
  }
  pts[kept] = GridPoint{kSentinelMm, kSentinelMm, 0.0f, 0.0f, 0.0f};
}

}  // namespace

bool NodeGridView::occupied_cell(std::int32_t ix, std::int32_t iy) const {
  if (ix < 0 || iy < 0 || static_cast<std::uint32_t>(ix) >= width ||
      static_cast<std::uint32_t>(iy) >= height) {
    return false;
  }
  const std::uint32_t idx = static_cast<std::uint32_t>(iy) * width + static_cast<std::uint32_t>(ix);
  return ((bits[idx >> 6] >> (idx & 63u)) & 1u) != 0;
}

bool NodeGridView::occupied_at(float x_mm, float y_mm) const {
  return occupied_index_at(x_mm, y_mm) >= 0;
}

std::int32_t NodeGridView::occupied_index_at(float x_mm, float y_mm) const {
  const float fx = (x_mm - origin_x_mm) / kGridCellMm;
  const float fy = (y_mm - origin_y_mm) / kGridCellMm;
  if (!(fx >= 0.0f) || !(fy >= 0.0f) || fx >= static_cast<float>(width) || fy >= static_cast<float>(height)) {
    return -1;
  }
  const std::uint32_t idx = static_cast<std::uint32_t>(fy) * width + static_cast<std::uint32_t>(fx);
  const std::uint64_t word = bits[idx >> 6];
  const std::uint32_t bit = idx & 63u;
  if (((word >> bit) & 1u) == 0) return -1;
  const std::uint64_t below = bit == 0 ? 0 : (word & ((std::uint64_t{1} << bit) - 1u));
  return static_cast<std::int32_t>(rank[idx >> 6]) + __builtin_popcountll(below);
}

const GridPoint& NodeGridView::nearest_point(float x_mm, float y_mm) const {
  const float max_x = static_cast<float>(width) - 1.0f;
  const float max_y = static_cast<float>(height) - 1.0f;
  float fx = (x_mm - origin_x_mm) / kGridCellMm;
  float fy = (y_mm - origin_y_mm) / kGridCellMm;
  fx = fx < 0.0f ? 0.0f : (fx > max_x ? max_x : fx);
  fy = fy < 0.0f ? 0.0f : (fy > max_y ? max_y : fy);
  const std::uint32_t idx = static_cast<std::uint32_t>(fy) * width + static_cast<std::uint32_t>(fx);
  return points[nearest[idx]];
}

void NodeGrids::clear() {
  count_ = 0;
  words_used_ = 0;
  points_used_ = 0;
  ignored_points_ = 0;
  overflow_count_ = 0;
}

NodeGridView NodeGrids::view(std::size_t node) const {
  const Entry& e = entries_[node];
  NodeGridView v;
  v.origin_x_mm = e.origin_x_mm;
  v.origin_y_mm = e.origin_y_mm;
  v.width = e.width;
  v.height = e.height;
  v.bits = bits_ + e.first_word;
  v.rank = rank_ + e.first_word;
  v.occupied_count = e.occupied_count;
  v.nearest = nearest_ + (e.first_word * 64);
  v.points = points_ + e.first_point;
  v.point_count = e.point_count;
  return v;
}

Status NodeGrids::build(std::uint16_t node, Span<const Point2> scan_mm) {
  if (node != count_ || count_ >= kMaxNodes) return Status::kOutOfRange;
  if (scan_mm.empty()) return Status::kEmptyInput;
  if (scan_mm.size() > kMaxScanPoints) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  for (const Point2& p : scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  const KeptPoints box = kept_points(scan_mm);
  ignored_points_ += box.ignored;
  if (box.kept == 0) return Status::kEmptyInput;
  const std::uint32_t kept = box.kept;

  Entry e;
  e.origin_x_mm = box.min_x_mm - kGridMarginMm;
  e.origin_y_mm = box.min_y_mm - kGridMarginMm;
  e.width = cells_for(box.max_x_mm - box.min_x_mm + 2.0f * kGridMarginMm);
  e.height = cells_for(box.max_y_mm - box.min_y_mm + 2.0f * kGridMarginMm);
  const std::size_t cells = static_cast<std::size_t>(e.width) * e.height;
  const std::size_t words = (cells + 63) / 64;
  if (words_used_ + words > kGridPoolWords || points_used_ + kept + 1 > kGridPointPool) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  e.first_word = static_cast<std::uint32_t>(words_used_);
  e.first_point = static_cast<std::uint32_t>(points_used_);
  e.point_count = kept;

  // Points, then the sentinel.
  GridPoint* pts = points_ + e.first_point;
  copy_kept_points(scan_mm, pts, kept);
  compute_normals(pts, kept);
  e.occupied_count = rasterize(e, pts, words);

  words_used_ += words;
  points_used_ += kept + 1;
  entries_[count_] = e;
  fill_field(e);
  ++count_;
  return Status::kOk;
}

std::uint32_t NodeGrids::rasterize(const Entry& e, const GridPoint* pts, std::size_t words) {
  // Binary image and rank table.
  std::uint64_t* bits = bits_ + e.first_word;
  for (std::size_t w = 0; w < words; ++w) bits[w] = 0;
  for (std::uint32_t i = 0; i < e.point_count; ++i) {
    const std::uint32_t ix = static_cast<std::uint32_t>((pts[i].x_mm - e.origin_x_mm) / kGridCellMm);
    const std::uint32_t iy = static_cast<std::uint32_t>((pts[i].y_mm - e.origin_y_mm) / kGridCellMm);
    if (ix >= e.width || iy >= e.height) continue;  // cannot happen: the margin contains every point
    const std::uint32_t idx = iy * e.width + ix;
    bits[idx >> 6] |= std::uint64_t{1} << (idx & 63u);
  }
  std::uint32_t occupied = 0;
  std::uint16_t* rank = rank_ + e.first_word;
  for (std::size_t w = 0; w < words; ++w) {
    rank[w] = static_cast<std::uint16_t>(occupied);
    occupied += static_cast<std::uint32_t>(__builtin_popcountll(bits[w]));
  }
  return occupied;
}

void NodeGrids::compute_normals(GridPoint* points, std::uint32_t count) {
  const float r2 = squared(kNormalRadiusMm);
  for (std::uint32_t i = 0; i < count; ++i) {
    const float px = points[i].x_mm, py = points[i].y_mm;
    // Moments relative to the point itself (well conditioned).
    float n = 0.0f, sx = 0.0f, sy = 0.0f, sxx = 0.0f, sxy = 0.0f, syy = 0.0f;
    std::uint32_t neighbours = 0;
    for (std::uint32_t j = 0; j < count; ++j) {
      const float dx = points[j].x_mm - px, dy = points[j].y_mm - py;
      if (dx * dx + dy * dy > r2) continue;
      if (j != i) ++neighbours;
      n += 1.0f;
      sx += dx;
      sy += dy;
      sxx += dx * dx;
      sxy += dx * dy;
      syy += dy * dy;
    }
    points[i].nx = 0.0f;
    points[i].ny = 0.0f;
    points[i].slack2_mm2 = 0.0f;
    if (neighbours < kNormalMinNeighbours) continue;
    const float mx = sx / n, my = sy / n;
    const float a = sxx / n - mx * mx, b = sxy / n - mx * my, c = syy / n - my * my;
    const float half_trace = 0.5f * (a + c);
    const float root = std::sqrt(squared(0.5f * (a - c)) + b * b);
    const float lmax = half_trace + root, lmin = half_trace - root;
    if (!(lmax > 0.0f) || lmin > kNormalMaxFlatness * lmax) continue;
    const float phi = 0.5f * std::atan2(2.0f * b, a - c);  // direction of the line
    points[i].nx = -std::sin(phi);
    points[i].ny = std::cos(phi);
    points[i].slack2_mm2 = squared(kLineSlackMm);
  }
}

void NodeGrids::fill_field(const Entry& e) {
  const std::uint32_t fw = e.width, fh = e.height;
  std::uint16_t* field = nearest_ + (e.first_word * 64);
  const GridPoint* pts = points_ + e.first_point;
  const std::uint16_t none = static_cast<std::uint16_t>(e.point_count);
  for (std::size_t c = 0; c < static_cast<std::size_t>(fw) * fh; ++c) field[c] = none;
  const float r2 = squared(kFieldRadiusMm);
  const std::int32_t reach = static_cast<std::int32_t>(std::ceil(kFieldRadiusMm / kGridCellMm)) + 1;
  for (std::uint32_t i = 0; i < e.point_count; ++i) {
    const float px = pts[i].x_mm, py = pts[i].y_mm;
    const std::int32_t cx = static_cast<std::int32_t>((px - e.origin_x_mm) / kGridCellMm);
    const std::int32_t cy = static_cast<std::int32_t>((py - e.origin_y_mm) / kGridCellMm);
    for (std::int32_t fy = cy - reach; fy <= cy + reach; ++fy) {
      if (fy < 0 || fy >= static_cast<std::int32_t>(fh)) continue;
      const float centre_y = e.origin_y_mm + (static_cast<float>(fy) + 0.5f) * kGridCellMm;
      for (std::int32_t fx = cx - reach; fx <= cx + reach; ++fx) {
        if (fx < 0 || fx >= static_cast<std::int32_t>(fw)) continue;
        const float centre_x = e.origin_x_mm + (static_cast<float>(fx) + 0.5f) * kGridCellMm;
        const float d2 = squared(centre_x - px) + squared(centre_y - py);
        if (d2 > r2) continue;
        std::uint16_t& slot = field[static_cast<std::uint32_t>(fy) * fw + static_cast<std::uint32_t>(fx)];
        const GridPoint& cur = pts[slot];
        if (slot == none || d2 < squared(centre_x - cur.x_mm) + squared(centre_y - cur.y_mm)) {
          slot = static_cast<std::uint16_t>(i);
        }
      }
    }
  }
}

}  // namespace hybridloc::algo
