// The robot board's configuration parser (firmware parse_robot_config), properties checked on every
// input:
//  1. it never crashes, never writes *out on a refusal, and a refusal has a reason, a zero-terminated
//     message and a line within the text (0 for the file as a whole);
//  2. an accepted configuration is one the devices take: node ids 1..127 and different, a baud rate
//     the LMS2xx speaks, an even frame within the camera path's size, non-zero counts within the
//     drive's 32-bit position, min below max, the tilt within its limits, zero-terminated paths.
#include <cmath>
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/firmware/robot_config.h"

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {

bool path_ok(const char* p) {
  return std::memchr(p, '\0', kConfigPathCapacity) != nullptr;
}

void check_accepted(const RobotConfig& c) {
  fuzz::require(c.pan_node >= 1 && c.pan_node <= 127 && c.tilt_node >= 1 && c.tilt_node <= 127);
  fuzz::require(c.pan_node != c.tilt_node);
  bool baud = false;
  for (const std::uint32_t b : kLaserBauds) baud = baud || b == c.laser_baud;
  fuzz::require(baud);
  fuzz::require(c.camera_width_px % 2 == 0 && c.camera_width_px >= 4 && c.camera_width_px <= 2560);
  fuzz::require(c.camera_height_px >= 1 && c.camera_height_px <= 720);
  fuzz::require(c.pan_counts_per_rad != 0.0 && std::fabs(c.pan_counts_per_rad) * 2.0 * M_PI <= 2147483647.0);
  fuzz::require(c.tilt_counts_per_rad != 0.0 &&
                std::fabs(c.tilt_counts_per_rad) * 2.0 * M_PI <= 2147483647.0);
  fuzz::require(c.pan_min_deg < c.pan_max_deg && c.tilt_min_deg < c.tilt_max_deg);
  fuzz::require(c.tilt_deg >= c.tilt_min_deg && c.tilt_deg <= c.tilt_max_deg);
  fuzz::require(c.directions >= 1 && c.directions <= 16);
  fuzz::require(std::isfinite(c.camera_height_mm) && c.camera_height_mm >= 0.0 &&
                c.camera_height_mm <= 5000.0);
  fuzz::require(path_ok(c.can_interface) && path_ok(c.laser_front) && path_ok(c.laser_back) &&
                path_ok(c.camera) && path_ok(c.calibration));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Span<const char> text(reinterpret_cast<const char*>(data), size);
  RobotConfig cfg;
  cfg.directions = 200;  // a marker: a refusal leaves *out untouched
  ConfigError e;
  const Status s = parse_robot_config(text, &cfg, &e);
  if (s == Status::kOk) {
    check_accepted(cfg);
    return 0;
  }
  fuzz::require(cfg.directions == 200);
  fuzz::require(e.reason != nullptr && e.reason[0] != '\0');
  fuzz::require(std::memchr(e.message, '\0', sizeof e.message) != nullptr && e.message[0] != '\0');
  std::size_t lines = size > 0 ? 1 : 0;
  for (std::size_t i = 0; i < size; ++i) lines += data[i] == '\n' ? 1 : 0;
  fuzz::require(e.line <= lines);
  return 0;
}
