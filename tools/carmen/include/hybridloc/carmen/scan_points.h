// From the ranges of a CARMEN laser line to 2D points in the sensor frame.
//
// Sensor frame: x forward, y left, millimetres. Beam i of n points at
// start_rad + i * step_rad, start = -90° (right); the step is 180°/(n-1) for
// n = 181 or 361 (both ends measured) and 180°/n for n = 180 or 360.
// A reading at (or within no_return_margin_m below) the scanner's maximum range is
// "no return" and is dropped, as is any reading <= 0. The margin exists because the
// logs do not store one exact maximum: Intel's no-return readings are 81.83 m,
// Seattle's 81.87 to 81.91 m, Freiburg's 81.91 m, ACES's 50 m.
#pragma once

#include <cstddef>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/carmen/log.h"

namespace hybridloc::carmen {

inline constexpr double kDefaultMaxRangeM = 81.91;  // SICK LMS2xx in cm mode (ACES: 50 m)
inline constexpr double kDefaultNoReturnMarginM = 0.1;

struct BeamGeometry {
  double start_rad = 0.0;
  double step_rad = 0.0;
};

// False for a beam count whose step is not defined (anything but 180, 181, 360, 361).
bool beam_geometry(std::size_t beam_count, BeamGeometry* out);

struct PointOptions {
  double max_range_m = kDefaultMaxRangeM;
  double no_return_margin_m = kDefaultNoReturnMarginM;
};

// The returns of `scan` as points in its sensor frame (mm), in beam order.
// Appends nothing for a scan with an unsupported beam count.
void scan_points_mm(const LaserScan& scan, const PointOptions& options, std::vector<algo::Point2>* out);

// The maximum range a log declares (PARAM robot_front_laser_max or laser_front_laser_max_range),
// else kDefaultMaxRangeM.
double declared_max_range_m(const Log& log);

}  // namespace hybridloc::carmen
