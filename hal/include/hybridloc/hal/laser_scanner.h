// LaserScanner: one 2D laser range finder that delivers scans of ranges at evenly spaced beam angles.
// Laser frame: x forward, y left, angles counter-clockwise from +x; a 180° unit sweeps -90°..+90°.
// Implementations: Lms2xxScanner (SICK telegrams over a SerialPort).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal {

inline constexpr std::size_t kLaserMaxBeams = kLmsMaxScanValues;  // beams per scan

enum class BeamCode : std::uint8_t {
  kValid,        // range_mm holds a measured range
  kBeyondRange,  // nothing within the maximum range; range_mm = 0
  kNoValue,      // no valid measurement (dazzle, error code); range_mm = 0
};

// One scan in the laser frame. Beam i is at angle first_angle_rad + i * step_rad.
struct LaserScan {
  std::uint64_t stamp_us = 0;      // Clock time when the scan's last byte was received
  std::uint32_t sequence = 0;      // scans delivered since the driver was constructed (1, 2, ...)
  double first_angle_rad = 0.0;    // angle of beam 0 in the laser frame
  double step_rad = 0.0;           // angle between beams, > 0 (counter-clockwise)
  std::uint16_t count = 0;         // beams in range_mm / code
  std::uint8_t device_status = 0;  // the device's raw status byte (vendor-specific)
  std::uint32_t range_mm[kLaserMaxBeams] = {};
  BeamCode code[kLaserMaxBeams] = {};
};

class LaserScanner {
 public:
  virtual ~LaserScanner() = default;

  // Brings the unit up (open, negotiate, configure, start streaming). Safe to call again from any
  // state: it is also the recovery path after read_scan() returned kTimeout or kDeviceUnavailable.
  virtual Status start() = 0;
  // Waits up to timeout_ms for the next intact scan. kTimeout when none arrived (the unit went
  // silent: call start() to re-initialize), kDeviceUnavailable after an unplug (call start() to
  // reopen), kInvalidArgument for a null scan.
  virtual Status read_scan(LaserScan* scan, std::uint32_t timeout_ms) = 0;
  // The status of the last start() or read_scan().
  virtual Status status() const = 0;
};

}  // namespace hybridloc::hal
