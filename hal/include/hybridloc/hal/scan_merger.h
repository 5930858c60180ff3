// ScanMerger: two 180° laser scans (front and back unit) with their mounting poses -> one 360° scan of
// points in the robot frame (x forward, y left, mm) with one time stamp. Pure: no clock, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/laser_scanner.h"

namespace hybridloc::hal {

inline constexpr std::size_t kMergedScanMaxPoints = 2 * kLaserMaxBeams;  // >= 2 x 361
static_assert(kMergedScanMaxPoints >= 722, "two 361-beam scans must fit");

// Pose of a laser frame in the robot frame.
struct LaserMount {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_rad = 0.0;
};

struct MergedPoint {
  float x_mm = 0.0f;  // robot frame
  float y_mm = 0.0f;
  std::uint8_t unit = 0;   // 0: the first scan (front), 1: the second (back)
  std::uint16_t beam = 0;  // beam index in that unit's scan
};

struct MergedScan {
  std::uint64_t stamp_us = 0;  // the later of the two scans' stamps
  StaticVector<MergedPoint, kMergedScanMaxPoints> points;
};

struct ScanMergerConfig {
  LaserMount mounts[2] = {{150.0, 0.0, 0.0}, {-150.0, 0.0, 3.14159265358979323846}};
  std::uint64_t max_skew_us = 50000;  // pairs whose stamps differ more are refused
  std::uint32_t max_range_mm = 8182;  // valid beams beyond this are dropped
};

struct ScanMergerCounters {
  std::uint32_t merged = 0;         // pairs merged
  std::uint32_t single = 0;         // half scans of one unit alone
  std::uint32_t skew_rejected = 0;  // pairs refused: stamps too far apart
  std::uint32_t invalid_input = 0;  // pairs refused: bad scan or configuration
  std::uint32_t beams_dropped = 0;  // beams without a valid range (or beyond max_range_mm)
};

class ScanMerger {
 public:
  explicit ScanMerger(const ScanMergerConfig& config = ScanMergerConfig());

  // kInvalidArgument for a null pointer, a non-finite mount or angle, a step <= 0 or a count above
  // kLaserMaxBeams; kOutOfRange when the stamps are more than max_skew_us apart. `out` is cleared
  // first and holds the merged scan only on kOk.
  Status merge(const LaserScan& first, const LaserScan& second, MergedScan* out);

  // One unit's scan alone (the other unit is down): the half scan of `unit` (0 or 1) in {R}.
  // kInvalidArgument for a bad scan, mount or unit. Counted in `single` on kOk.
  Status single(const LaserScan& scan, std::uint8_t unit, MergedScan* out);

  const ScanMergerConfig& config() const { return config_; }
  const ScanMergerCounters& counters() const { return counters_; }

 private:
  Status append(const LaserScan& scan, std::uint8_t unit, MergedScan* out);

  ScanMergerConfig config_;
  ScanMergerCounters counters_;
};

}  // namespace hybridloc::hal
