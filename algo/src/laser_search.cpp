// LaserGlobalSearch: grid search of poses per node scored by the eq. 9 overlap, with non-maximum
// suppression per node and a cap over the map.
#include "hybridloc/algo/laser_search.h"

#include <cmath>

namespace hybridloc::algo {
namespace {

// Keeps `s` among the node's best (at most `keep`, distinct), in `pool` sorted by overlap descending.
void offer(VectorRef<LaserSearchSeed>& pool, std::size_t first, std::size_t keep, const LaserSearchSeed& s,
           const LaserSearchConfig& c) {
  const double distinct_rad = c.distinct_deg * kPi / 180.0;
  for (std::size_t i = first; i < pool.size(); ++i) {
    LaserSearchSeed& o = pool[i];
    const double dx = o.seed.coarse.x_mm - s.seed.coarse.x_mm, dy = o.seed.coarse.y_mm - s.seed.coarse.y_mm;
    const double dt = std::fabs(wrap_angle_rad(o.seed.coarse.theta_rad - s.seed.coarse.theta_rad));
    if (dx * dx + dy * dy < static_cast<double>(c.distinct_mm) * c.distinct_mm && dt < distinct_rad) {
      if (s.overlap > o.overlap) o = s;  // the same place, better pose
      // Restore the order after an improvement.
      for (std::size_t j = i; j > first && pool[j].overlap > pool[j - 1].overlap; --j) {
        const LaserSearchSeed t = pool[j];
        pool[j] = pool[j - 1];
        pool[j - 1] = t;
      }
      return;
    }
  }
  if (pool.size() - first < keep) {
    if (pool.push_back(s) != Status::kOk) return;
  } else if (s.overlap > pool.back().overlap) {
    pool.back() = s;
  } else {
    return;
  }
  for (std::size_t j = pool.size() - 1; j > first && pool[j].overlap > pool[j - 1].overlap; --j) {
    const LaserSearchSeed t = pool[j];
    pool[j] = pool[j - 1];
    pool[j - 1] = t;
  }
}

}  // namespace

void subsample_for_search(Span<const Point2> scan_mm, LaserSearchSubsample* out) {
  out->clear();
  const std::size_t n = scan_mm.size() < kLaserSearchScanPoints ? scan_mm.size() : kLaserSearchScanPoints;
  for (std::size_t i = 0; i < n; ++i) (void)out->push_back(scan_mm[i * scan_mm.size() / n]);
}

Status LaserGlobalSearch::search(const Map& map, Span<const Point2> scan_mm, const LaserSearchConfig& config,
                                 FinePoseEstimator& scorer, VectorRef<LaserSearchSeed>& out) {
  out.clear();
  pool_.clear();
  for (std::uint32_t& b : node_best_) b = 0;
  if (scan_mm.empty()) return Status::kEmptyInput;
  if (!(config.step_mm > 0.0f) || !(config.step_deg > 0.0f) || config.seeds_per_node == 0) {
    return Status::kInvalidArgument;
  }
  if (!map.finalized()) return Status::kMapNotFinalized;
  subsample_for_search(scan_mm, &subsample_);

  const std::size_t headings = static_cast<std::size_t>(std::ceil(360.0 / config.step_deg));
  const std::size_t keep = config.seeds_per_node < pool_.capacity() / kMaxNodes
                               ? config.seeds_per_node
                               : pool_.capacity() / kMaxNodes;
  for (std::size_t node = 0; node < map.node_count(); ++node) {
    const MapNode& nd = map.node(node);
    const bool has_region = nd.region_mm.size() >= 3;
    float x0 = -kLaserSearchRadiusMm, x1 = kLaserSearchRadiusMm, y0 = -kLaserSearchRadiusMm,
          y1 = kLaserSearchRadiusMm;
    if (has_region) {
      x0 = x1 = nd.region_mm[0].x_mm;
      y0 = y1 = nd.region_mm[0].y_mm;
      for (const Point2& v : nd.region_mm) {
        x0 = v.x_mm < x0 ? v.x_mm : x0;
        x1 = v.x_mm > x1 ? v.x_mm : x1;
        y0 = v.y_mm < y0 ? v.y_mm : y0;
        y1 = v.y_mm > y1 ? v.y_mm : y1;
      }
    }
    const std::size_t nx = static_cast<std::size_t>((x1 - x0) / config.step_mm) + 1;
    const std::size_t ny = static_cast<std::size_t>((y1 - y0) / config.step_mm) + 1;
    if (nx * ny * headings > kLaserSearchMaxPosesPerNode) return Status::kCapacityExceeded;
    const std::size_t first = pool_.size();
    for (std::size_t iy = 0; iy < ny; ++iy) {
      for (std::size_t ix = 0; ix < nx; ++ix) {
        const Point2 p{x0 + static_cast<float>(ix) * config.step_mm,
                       y0 + static_cast<float>(iy) * config.step_mm};
        if (has_region ? !polygon_contains(nd.region_mm.data(), nd.region_mm.size(), p)
                       : p.x_mm * p.x_mm + p.y_mm * p.y_mm > kLaserSearchRadiusMm * kLaserSearchRadiusMm) {
          continue;
        }
        for (std::size_t h = 0; h < headings; ++h) {
          const Pose2 pose{p.x_mm, p.y_mm,
                           wrap_angle_rad(static_cast<double>(h) * config.step_deg * kPi / 180.0)};
          const Result<std::uint32_t> o =
              scorer.overlap_count(map, static_cast<std::uint16_t>(node), subsample_.span(), pose);
          if (!o.ok()) return o.status();
          if (o.value() > node_best_[node]) node_best_[node] = o.value();
          offer(pool_, first, keep,
                LaserSearchSeed{FineSeed{static_cast<std::uint16_t>(node), pose}, o.value()}, config);
        }
      }
    }
  }
  // Best over the map first, at most out's capacity.
  while (!pool_.empty() && !out.full()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < pool_.size(); ++i) {
      if (pool_[i].overlap > pool_[best].overlap) best = i;
    }
    (void)out.push_back(pool_[best]);
    pool_[best] = pool_.back();
    (void)pool_.resize_down(pool_.size() - 1);
  }
  return out.empty() ? Status::kNoCandidates : Status::kOk;
}

}  // namespace hybridloc::algo
