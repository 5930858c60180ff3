#include "hybridloc/hal/scan_merger.h"

#include <cmath>

namespace hybridloc::hal {

namespace {

bool finite_mount(const LaserMount& m) {
  return std::isfinite(m.x_mm) && std::isfinite(m.y_mm) && std::isfinite(m.theta_rad);
}

bool valid_scan(const LaserScan& s) {
  return s.count <= kLaserMaxBeams && std::isfinite(s.first_angle_rad) && std::isfinite(s.step_rad) &&
         s.step_rad > 0.0;
}

}  // namespace

ScanMerger::ScanMerger(const ScanMergerConfig& config) : config_(config) {}

Status ScanMerger::merge(const LaserScan& first, const LaserScan& second, MergedScan* out) {
  if (out == nullptr) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  out->points.clear();
  out->stamp_us = 0;
  if (!finite_mount(config_.mounts[0]) || !finite_mount(config_.mounts[1]) || !valid_scan(first) ||
      !valid_scan(second)) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  const std::uint64_t skew_us =
      first.stamp_us > second.stamp_us ? first.stamp_us - second.stamp_us : second.stamp_us - first.stamp_us;
  if (skew_us > config_.max_skew_us) {
    ++counters_.skew_rejected;
    return Status::kOutOfRange;
  }
  HL_TRY(append(first, 0, out));
  HL_TRY(append(second, 1, out));
  out->stamp_us = first.stamp_us > second.stamp_us ? first.stamp_us : second.stamp_us;
  ++counters_.merged;
  return Status::kOk;
}

Status ScanMerger::single(const LaserScan& scan, std::uint8_t unit, MergedScan* out) {
  if (out == nullptr || unit > 1) {
    ++counters_.invalid_input;
    return Status::kInvalidArgument;
  }
  out->points.clear();
  out->stamp_us = 0;
  if (!finite_mount(config_.mounts[unit]) || !valid_scan(scan)) {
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
    // Capacity is 2 x kLaserMaxBeams and each scan has at most kLaserMaxBeams beams: cannot overflow.
    HL_TRY(out->points.push_back(p));
  }
  return Status::kOk;
}

}  // namespace hybridloc::hal
