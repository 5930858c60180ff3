#include "hybridloc/carmen/scan_points.h"

#include <cmath>

#include "text_fields.h"

namespace hybridloc::carmen {

bool beam_geometry(std::size_t beam_count, BeamGeometry* out) {
  double step_deg = 0.0;
  switch (beam_count) {
    case 181:
    case 361:
      step_deg = 180.0 / static_cast<double>(beam_count - 1);
      break;
    case 180:
    case 360:
      step_deg = 180.0 / static_cast<double>(beam_count);
      break;
    default:
      return false;
  }
  out->start_rad = algo::deg_to_rad(-90.0);
  out->step_rad = algo::deg_to_rad(step_deg);
  return true;
}

void scan_points_mm(const LaserScan& scan, const PointOptions& options, std::vector<algo::Point2>* out) {
  BeamGeometry g;
  if (!beam_geometry(scan.ranges_m.size(), &g)) return;
  const double no_return_m = options.max_range_m - options.no_return_margin_m;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r_m = scan.ranges_m[i];
    if (!(r_m > 0.0) || r_m >= no_return_m) continue;
    const double a = g.start_rad + static_cast<double>(i) * g.step_rad;
    out->push_back(algo::Point2{static_cast<float>(1000.0 * r_m * std::cos(a)),
                                static_cast<float>(1000.0 * r_m * std::sin(a))});
  }
}

double declared_max_range_m(const Log& log) {
  for (const char* name : {"robot_front_laser_max", "laser_front_laser_max_range"}) {
    const Param* p = log.param(name);
    double v = 0.0;
    if (p != nullptr && detail::parse_double(p->value, &v) && v > 0.0) return v;
  }
  return kDefaultMaxRangeM;
}

}  // namespace hybridloc::carmen
