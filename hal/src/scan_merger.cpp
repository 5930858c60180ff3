#include "hybridloc/hal/scan_merger.h"

#include <cmath>

namespace hybridloc::hal {

namespace {

bool finite_mount(const LaserMount& m) {
  return std::isfinite(m.x_mm) && std::isfinite(m.y_mm) && std::isfinite(m.theta_rad);
}

bool valid_scan(const LaserScan* s) {
  return s != nullptr && s->count <= kLaserMaxBeams && std::isfinite(s->first_angle_rad) &&
         std::isfinite(s->step_rad) && s->step_rad > 0.0;
}

}  // namespace

ScanMerger::ScanMerger(const ScanMergerConfig& config) : config_(config) {}

bool ScanMerger::valid_config() const {
  if (config_.count < 1 || config_.count > kMaxLasers) return false;
  for (std::size_t u = 0; u < config_.count; ++u) {
    if (!finite_mount(config_.mounts[u])) return false;
  }
  return true;
}

Status ScanMerger::merge(Span<const LaserScan* const> scans, MergedScan* out) {
  if (out == nullptr) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  out->points.clear();
  out->stamp_us = 0;
  bool valid = valid_config() && scans.size() == config_.count;
  for (std::size_t u = 0; valid && u < scans.size(); ++u) valid = valid_scan(scans[u]);
  if (!valid) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  std::uint64_t earliest_us = scans[0]->stamp_us, latest_us = scans[0]->stamp_us;
  for (const LaserScan* s : scans) {
    if (s->stamp_us < earliest_us) earliest_us = s->stamp_us;
    if (s->stamp_us > latest_us) latest_us = s->stamp_us;
  }
  if (latest_us - earliest_us > config_.max_skew_us) {
    ++counters_.skew_rejected;
    return Status::kOutOfRange;
  }
  for (std::size_t u = 0; u < scans.size(); ++u) HL_TRY(append(*scans[u], static_cast<std::uint8_t>(u), out));
  out->stamp_us = latest_us;
  ++counters_.merged;
  return Status::kOk;
}

Status ScanMerger::merge(const LaserScan& first, const LaserScan& second, MergedScan* out) {
  const LaserScan* const both[2] = {&first, &second};
  return merge(Span<const LaserScan* const>(both), out);
}

Status ScanMerger::single(const LaserScan& scan, std::uint8_t unit, MergedScan* out) {
  if (out == nullptr || unit >= config_.count || unit >= kMaxLasers) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  out->points.clear();
  out->stamp_us = 0;
  if (!finite_mount(config_.mounts[unit]) || !valid_scan(&scan)) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  HL_TRY(append(scan, unit, out));
  out->stamp_us = scan.stamp_us;
  ++counters_.single;
  return Status::kOk;
}

Status ScanMerger::append(const LaserScan& scan, std::uint8_t unit, MergedScan* out) {
  const LaserMount& m = config_.mounts[unit];
  const double c = std::cos(m.theta_rad), s = std::sin(m.theta_rad);
  for (std::uint16_t i = 0; i < scan.count; ++i) {
    if (scan.code[i] != BeamCode::kValid || scan.range_mm[i] == 0 ||
        scan.range_mm[i] > config_.max_range_mm) {
      ++counters_.beams_dropped;
      continue;
    }
    const double a = scan.first_angle_rad + i * scan.step_rad;  // laser frame
    const double r = static_cast<double>(scan.range_mm[i]);
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    MergedPoint p;
    p.x_mm = static_cast<float>(m.x_mm + c * lx - s * ly);
    p.y_mm = static_cast<float>(m.y_mm + s * lx + c * ly);
    p.unit = unit;
    p.beam = i;
    // Capacity is kMaxLasers x kLaserMaxBeams and each scan has at most kLaserMaxBeams beams: cannot
    // overflow.
    HL_TRY(out->points.push_back(p));
  }
  return Status::kOk;
}

}  // namespace hybridloc::hal
