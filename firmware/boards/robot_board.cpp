// The `robot` board: the real drivers on the robot's Linux computer, wired from the configuration
// file (--config, robot_config.h; the defaults when none is given). Pan/tilt: SocketCanBus on the CAN
// interface + CanopenPanTilt (two CiA 402 axes). Lasers: two Lms2xxScanner over TermiosSerialPort.
// Camera: V4l2StereoCamera (side-by-side UVC frame) through the kernel's V4L2. A device that cannot be
// opened is reported down by the service, which goes on with the others; the drivers reopen their
// devices when they come back. Time: CLOCK_MONOTONIC. All objects live in this file's static storage.
#include <errno.h>
#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <new>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/board_registry.h"
#include "hybridloc/firmware/robot_config.h"
#include "hybridloc/hal/canopen_pan_tilt.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/lms2xx_scanner.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/hal/termios_serial_port.h"
#include "hybridloc/hal/v4l2_io.h"
#include "hybridloc/hal/v4l2_stereo_camera.h"
#include "regular_file.h"

namespace hybridloc::firmware {
namespace {

using algo::deg_to_rad;

class RobotBoard final : public Board {
 public:
  Status init(const BoardOptions& options, const char** error) {
    if (options.config_path != nullptr) {
      // A regular file only (a FIFO, a directory, a device is refused by name, without blocking), at
      // most kConfigMaxBytes.
      static char text[kConfigMaxBytes];
      const std::size_t n =
          read_regular_file("config", options.config_path, text, sizeof text, message_, sizeof message_);
      if (message_[0] != '\0') {
        *error = message_;
        return Status::kDeviceUnavailable;
      }
      ConfigError e;
      if (parse_robot_config(Span<const char>(text, n), &config_, &e) != Status::kOk) {
        std::snprintf(message_, sizeof message_, "config %s: %s", options.config_path, e.message);
        *error = message_;
        return Status::kParseError;
      }
    }
    const MountPose* mounts[hal::kRobotLasers] = {&config_.laser_front_mount, &config_.laser_back_mount};
    geometry_.lasers.count = hal::kRobotLasers;
    for (std::size_t u = 0; u < hal::kRobotLasers; ++u) {
      geometry_.lasers.mounts[u] =
          hal::LaserMount{mounts[u]->x_mm, mounts[u]->y_mm, deg_to_rad(mounts[u]->theta_deg)};
    }
    geometry_.directions = config_.directions;
    geometry_.tilt_rad = deg_to_rad(config_.tilt_deg);
    geometry_.camera.mount.height_mm = config_.camera_height_mm;
    geometry_.calibration_path = config_.calibration;  // raw images: rectified with this file
    return Status::kOk;
  }

  const char* name() const override { return "robot"; }
  const char* message() const override { return message_; }

  Status start() override {
    // Pan/tilt. A CAN interface that cannot be opened leaves the mount down (reported, not fatal).
    hal::CanopenPanTiltConfig pt;
    pt.axes[0] = hal::CanopenAxisConfig{
        config_.pan_node, config_.pan_counts_per_rad,
        hal::AxisLimits{deg_to_rad(config_.pan_min_deg), deg_to_rad(config_.pan_max_deg)}, 0.0};
    pt.axes[1] = hal::CanopenAxisConfig{
        config_.tilt_node, config_.tilt_counts_per_rad,
        hal::AxisLimits{deg_to_rad(config_.tilt_min_deg), deg_to_rad(config_.tilt_max_deg)}, 0.0};
    bus_open_ = bus_.open(config_.can_interface) == Status::kOk;
    if (!bus_open_) {
      std::snprintf(message_, sizeof message_, "CAN interface %s: %s", config_.can_interface,
                    bus_.last_message());
    }
    new (pan_tilt_storage_) hal::CanopenPanTilt(bus_, clock_, pt);
    pan_tilt_ = reinterpret_cast<hal::CanopenPanTilt*>(pan_tilt_storage_);
    // Lasers: the scanners open their ports in start() (the service calls it).
    const char* paths[hal::kRobotLasers] = {config_.laser_front, config_.laser_back};
    for (std::size_t u = 0; u < hal::kRobotLasers; ++u) {
      hal::Lms2xxConfig lc;
      lc.path = paths[u];
      lc.target_baud = config_.laser_baud;
      new (scanner_storage_[u]) hal::Lms2xxScanner(ports_[u], clock_, lc);
      scanners_[u] = reinterpret_cast<hal::Lms2xxScanner*>(scanner_storage_[u]);
    }
    hal::V4l2CameraConfig cc;
    cc.device_path = config_.camera;
    cc.width_px = config_.camera_width_px;
    cc.height_px = config_.camera_height_px;
    new (camera_storage_) hal::V4l2StereoCamera(v4l2_, clock_, cc);
    camera_ = reinterpret_cast<hal::V4l2StereoCamera*>(camera_storage_);
    return Status::kOk;
  }

  hal::PanTilt* pan_tilt() override { return bus_open_ ? pan_tilt_ : nullptr; }
  hal::LaserScanner* laser(std::size_t unit) override {
    return unit < hal::kRobotLasers ? scanners_[unit] : nullptr;
  }
  hal::StereoCamera* camera() override { return camera_; }
  const BoardGeometry& geometry() const override { return geometry_; }
  std::uint64_t now_us() const override { return clock_.now_us(); }

  void pump(std::uint32_t ms) override {
    if (bus_open_ && pan_tilt_ != nullptr) {
      (void)pan_tilt_->service(ms);  // waits on the bus at most ms
      return;
    }
    const timespec t{0, static_cast<long>(ms == 0 ? 1 : ms) * 1000000L};
    ::nanosleep(&t, nullptr);
  }

 private:
  RobotConfig config_;
  BoardGeometry geometry_;
  char message_[256] = {};
  hal::MonotonicClock clock_;
  hal::SocketCanBus bus_;
  bool bus_open_ = false;
  // The drivers are built in start() from the configuration, in place: no heap.
  alignas(hal::CanopenPanTilt) unsigned char pan_tilt_storage_[sizeof(hal::CanopenPanTilt)];
  hal::CanopenPanTilt* pan_tilt_ = nullptr;
  hal::TermiosSerialPort ports_[hal::kRobotLasers];
  alignas(hal::Lms2xxScanner) unsigned char scanner_storage_[hal::kRobotLasers][sizeof(hal::Lms2xxScanner)];
  hal::Lms2xxScanner* scanners_[hal::kRobotLasers] = {};
  hal::LinuxV4l2Io v4l2_;
  alignas(hal::V4l2StereoCamera) unsigned char camera_storage_[sizeof(hal::V4l2StereoCamera)];
  hal::V4l2StereoCamera* camera_ = nullptr;
};

Board* make_robot_board(const BoardOptions& options, const char** error) {
  static RobotBoard board;
  static bool made = false;
  if (!made) {
    if (board.init(options, error) != Status::kOk) return nullptr;
    made = true;
  }
  return &board;
}

const BoardRegistration kRobotBoard("robot",
                                    "the robot's devices: SocketCAN pan/tilt, two LMS2xx lasers, V4L2 camera",
                                    &make_robot_board);

}  // namespace
}  // namespace hybridloc::firmware
