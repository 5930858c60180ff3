// The robot board's configuration file: `key = value` lines, `#` comments, read once at start-up
// from a byte span (no heap). It names the devices (CAN interface, node ids, serial ports, camera),
// the mounting poses and limits, and the calibration file. docs/firmware.md lists every key with
// its default; an unknown key, a bad value or a duplicate is refused with its line.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/scan_merger.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kConfigPathCapacity = 128;  // device paths, incl. the zero
inline constexpr std::size_t kConfigMaxBytes = 16 * 1024;

struct MountPose {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_deg = 0.0;
};

// The mount of the robot's laser `unit` as built (hal::kRobotLaserMounts), in degrees.
constexpr MountPose robot_laser_mount(std::size_t unit) {
  return MountPose{hal::kRobotLaserMounts[unit].x_mm, hal::kRobotLaserMounts[unit].y_mm,
                   algo::rad_to_deg(hal::kRobotLaserMounts[unit].theta_rad)};
}

struct RobotConfig {
  char can_interface[kConfigPathCapacity] = "can0";
  std::uint8_t pan_node = 5;
  std::uint8_t tilt_node = 6;
  double pan_counts_per_rad = 10000.0;
  double tilt_counts_per_rad = 10000.0;
  double pan_min_deg = -180.0;
  double pan_max_deg = 180.0;
  double tilt_min_deg = -30.0;
  double tilt_max_deg = 60.0;
  char laser_front[kConfigPathCapacity] = "/dev/ttyUSB0";
  char laser_back[kConfigPathCapacity] = "/dev/ttyUSB1";
  std::uint32_t laser_baud = 500000;
  MountPose laser_front_mount = robot_laser_mount(0);
  MountPose laser_back_mount = robot_laser_mount(1);
  char camera[kConfigPathCapacity] = "/dev/video0";
  std::uint32_t camera_width_px = 1280;  // the side-by-side frame (both eyes)
  std::uint32_t camera_height_px = 480;
  char calibration[kConfigPathCapacity] = "/etc/hybridloc/stereo.yml";
  double camera_height_mm = 1200.0;  // optical centre above the floor
  std::uint8_t directions = 8;
  double tilt_deg = 0.0;
};

inline constexpr std::size_t kConfigMessageCapacity = 224;  // ConfigError::message incl. the zero

// The LMS2xx's speeds (hal/lms2xx.h: modes 0x42, 0x41, 0x40, 0x48), the only laser_baud values.
inline constexpr std::uint32_t kLaserBauds[] = {9600, 19200, 38400, 500000};

struct ConfigError {
  const char* reason = "";  // what is wrong, without the line
  std::uint32_t line = 0;   // 0: the file as a whole (keys that do not go together)
  // "line 7: laser_baud 12345: the LMS2xx speaks 9600, 19200, 38400 or 500000 baud" (the key and the
  // value as written when the value is refused; the reason alone for line 0).
  char message[kConfigMessageCapacity] = {};
};

// Fills *out (starting from the defaults above). kParseError with the line for an unknown key, a
// duplicate, a value that is not a whole token of the key's type, a value the devices do not support
// (a node id outside 1..127, a baud rate the LMS2xx does not speak, a frame larger than the camera
// path holds, drive counts that overflow its 32-bit position, a tilt outside the tilt limits);
// kCapacityExceeded for a file over kConfigMaxBytes or a path over kConfigPathCapacity.
Status parse_robot_config(Span<const char> text, RobotConfig* out, ConfigError* error);

}  // namespace hybridloc::firmware
