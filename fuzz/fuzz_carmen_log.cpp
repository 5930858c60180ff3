// CARMEN laser logs (tools/carmen): arbitrary bytes read or are refused with "source:line: message"
// naming a line of the input; every scan read has a supported beam count and finite fields, and its
// points are finite.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/scan_points.h"

using namespace hybridloc;
using namespace hybridloc::carmen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  Log log;
  ParseError error;
  if (!parse_log(in, "fuzz.log", &log, &error)) {
    fuzz::require(error.source == "fuzz.log" && error.line >= 1 && error.line <= log.lines + 1);
    fuzz::require(!error.message.empty() && error.message.size() < 400);
    return 0;
  }
  std::vector<algo::Point2> points;
  const PointOptions options{declared_max_range_m(log), kDefaultNoReturnMarginM};
  for (const std::vector<LaserScan>* list : {&log.scans, &log.rear_scans}) {
    for (const LaserScan& s : *list) {
      const std::size_t n = s.ranges_m.size();
      fuzz::require(n == 180 || n == 181 || n == 360 || n == 361);
      fuzz::require(std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.theta_rad) &&
                    std::isfinite(s.ipc_timestamp_s));
      for (float r : s.ranges_m) fuzz::require(std::isfinite(r));
      points.clear();
      scan_points_mm(s, options, &points);
      fuzz::require(points.size() <= n);
      for (const algo::Point2& p : points) fuzz::require(algo::is_finite(p));
    }
  }
  for (const Odometry& o : log.odometry)
    fuzz::require(std::isfinite(o.x_m) && std::isfinite(o.ipc_timestamp_s));
  return 0;
}
