// ScanMerger: the scans of the robot's laser units (two 180° units, front and back, on the robot as
// built; up to kMaxLasers) with their mounting poses -> one scan of points in the robot frame (x
// forward, y left, mm) with one time stamp. Pure: no clock, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/math.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/laser_scanner.h"

namespace hybridloc::hal {

inline constexpr std::size_t kMaxLasers = 4;  // laser units of one robot
inline constexpr std::size_t kMergedScanMaxPoints = kMaxLasers * kLaserMaxBeams;
static_assert(kMergedScanMaxPoints >= 2 * 361, "two 361-beam scans must fit");

// Pose of a laser frame in the robot frame.
struct LaserMount {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_rad = 0.0;
};

// The robot's lasers as built, in unit order: the front unit 150 mm ahead of the centre looking
// forward, the back unit 150 mm behind it looking back. The one home of these mounts: the merger's
// default, the robot board's configuration defaults and the simulated worlds' lasers use them.
inline constexpr std::size_t kRobotLasers = 2;
inline constexpr LaserMount kRobotLaserMounts[kRobotLasers] = {{150.0, 0.0, 0.0}, {-150.0, 0.0, kPi}};

struct MergedPoint {
  float x_mm = 0.0f;  // robot frame
  float y_mm = 0.0f;
  std::uint8_t unit = 0;   // the unit's index (0 front, 1 back on the robot as built)
  std::uint16_t beam = 0;  // beam index in that unit's scan
};

struct MergedScan {
  std::uint64_t stamp_us = 0;  // the latest of the merged scans' stamps
  StaticVector<MergedPoint, kMergedScanMaxPoints> points;
};

struct ScanMergerConfig {
  // The units' mounts, units 0 .. count - 1 (the robot's as built by default).
  LaserMount mounts[kMaxLasers] = {kRobotLaserMounts[0], kRobotLaserMounts[1]};
  std::uint8_t count = kRobotLasers;
  std::uint64_t max_skew_us = 50000;  // scans whose stamps differ more are refused
  std::uint32_t max_range_mm = 8182;  // valid beams beyond this are dropped
};

struct ScanMergerCounters {
  std::uint32_t merged = 0;         // sets of every unit's scan merged
  std::uint32_t single = 0;         // half scans of one unit alone
  std::uint32_t skew_rejected = 0;  // sets refused: stamps too far apart
  std::uint32_t invalid_input = 0;  // sets refused: bad scan or configuration
  std::uint32_t beams_dropped = 0;  // beams without a valid range (or beyond max_range_mm)
};

class ScanMerger {
 public:
  explicit ScanMerger(const ScanMergerConfig& config = ScanMergerConfig());

  // Every unit's scan, `scans[u]` of unit u (config().count of them), merged in unit order (unit 0's
  // points first, each unit's in beam order). kInvalidArgument for a null pointer, another number of
  // scans, a unit count outside [1, kMaxLasers], a non-finite mount or angle, a step <= 0 or a count
  // above kLaserMaxBeams; kOutOfRange when the stamps are more than max_skew_us apart. `out` is
  // cleared first and holds the merged scan only on kOk.
  Status merge(Span<const LaserScan* const> scans, MergedScan* out);
  // The two units of the robot as built (config().count 2): merge({&first, &second}).
  Status merge(const LaserScan& first, const LaserScan& second, MergedScan* out);

  // One unit's scan alone (the others are down): the part of the scan `unit` sees, in {R}.
  // kInvalidArgument for a bad scan, mount or unit. Counted in `single` on kOk.
  Status single(const LaserScan& scan, std::uint8_t unit, MergedScan* out);

  const ScanMergerConfig& config() const { return config_; }
  const ScanMergerCounters& counters() const { return counters_; }

 private:
  bool valid_config() const;
  Status append(const LaserScan& scan, std::uint8_t unit, MergedScan* out);

  ScanMergerConfig config_;
  ScanMergerCounters counters_;
};

}  // namespace hybridloc::hal
