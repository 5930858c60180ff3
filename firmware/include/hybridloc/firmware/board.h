// Board: what the localization service runs on. A board owns the devices (real ones on the robot,
// simulated ones that speak the same wire protocols on a laptop) and the time they run in. The
// service sees only this interface; which board exists is decided by what the program links
// (boards register themselves, board_registry.h), never by #ifdef in the service.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/firmware/camera_pipeline.h"
#include "hybridloc/hal/laser_scanner.h"
#include "hybridloc/hal/odometry.h"
#include "hybridloc/hal/pan_tilt.h"
#include "hybridloc/hal/scan_merger.h"
#include "hybridloc/hal/stereo_camera.h"

namespace hybridloc::firmware {

class JsonWriter;

inline constexpr std::size_t kMaxLasers = hal::kMaxLasers;  // laser units of one board

// The lasers' names in answers and in `health` (unit order), and the part of the surroundings each
// one sees (for the degraded notes).
inline constexpr const char* kLaserNames[kMaxLasers] = {"laser_front", "laser_back", "laser_2", "laser_3"};
inline constexpr const char* kLaserViews[kMaxLasers] = {"front half", "back half", "laser_2's part",
                                                        "laser_3's part"};

// The robot's sensor layout.
struct BoardGeometry {
  // The lasers' mounts in the robot frame {R}, units 0 .. lasers.count - 1 (front and back on the
  // robot as built); Board::laser(u) is unit u.
  hal::ScanMergerConfig lasers;
  std::uint8_t directions = 8;  // camera pan directions over 360 deg, direction 0 = robot +x
  double tilt_rad = 0.0;        // tilt of every view
  // The camera's mount and, for a camera that delivers rectified images, their geometry
  // (camera.directions is set from `directions` by the service).
  CameraSetup camera;
  // The stereo calibration file of a camera that delivers raw images ("" when it needs none); the
  // program reads it at boot (docs/calibration.md).
  const char* calibration_path = "";
};

// A camera that delivers features rather than images: the features one view direction sees, in
// {R}, for the pan/tilt angles the mount reached. The simulated board offers it (the feature-level
// camera of host_sim); a board whose camera delivers images returns no FeatureCamera and the
// service runs its image pipeline on the captured frames.
class FeatureCamera {
 public:
  virtual ~FeatureCamera() = default;
  // Appends to `out`; kCapacityExceeded (what fitted is kept) when it is full;
  // kDeviceUnavailable when the camera is down.
  virtual Status features(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out) = 0;
};

// What only a simulated board can do: move the simulated robot, break its devices.
class SimControls {
 public:
  virtual ~SimControls() = default;
  // Puts the simulated robot at this pose of the world (= the map frame of the built-in home).
  virtual Status place_robot(double x_mm, double y_mm, double theta_rad) = 0;
  // A named device fault (the sim board lists its own); kInvalidArgument for an unknown fault.
  virtual Status inject_fault(const char* fault) = 0;
};

// The recorded place a replay board stands at (ReplayControls::goto_mark).
struct ReplayMark {
  const char* node = "";          // the node's name as recorded
  std::uint32_t station = 0;      // 0: the node point; k >= 1: its k-th station
  std::uint32_t stations = 0;     // stations recorded of that node (node point included)
  std::uint32_t views = 0;        // camera views recorded there
  std::uint32_t scan_points = 0;  // returns of the recorded scan
  std::uint64_t stamp_ns = 0;     // the recorded scan's stamp
};

// What only a replay board can do: stand the robot at a recorded node point or station, so that its
// devices deliver what was recorded there.
class ReplayControls {
 public:
  virtual ~ReplayControls() = default;
  // kOk with *mark; kOutOfRange for a node or station the recording does not hold, kDeviceUnavailable
  // when the recording could not be read (Board::message() says why).
  virtual Status goto_mark(const char* node, std::uint32_t station, ReplayMark* mark) = 0;
};

class Board {
 public:
  virtual ~Board() = default;

  virtual const char* name() const = 0;
  // Creates and opens the devices. A device that cannot be opened is reported by its own state
  // (the service goes on without it); kOk unless the board itself cannot run (message() says why).
  virtual Status start() = 0;
  virtual const char* message() const { return ""; }

  // nullptr when the board has no such device.
  virtual hal::PanTilt* pan_tilt() = 0;
  virtual hal::LaserScanner* laser(std::size_t unit) = 0;  // unit < geometry().lasers.count
  virtual hal::StereoCamera* camera() = 0;
  virtual FeatureCamera* feature_camera() { return nullptr; }
  virtual const BoardGeometry& geometry() const = 0;

  // Monotonic time of the board's devices, microseconds.
  virtual std::uint64_t now_us() const = 0;
  // Lets the devices make progress for about `ms` (serves the pan/tilt's bus; on the simulated
  // board also steps the simulated devices and their clock).
  virtual void pump(std::uint32_t ms) = 0;
  // CPU time the board's simulated devices (a rendered camera, the feature-level camera) spent in the
  // calling thread, microseconds, so that the service can report its own (0 on real devices).
  virtual std::uint64_t simulated_cpu_us() const { return 0; }

  // The board's own odometry (odom frame -> base_link on the board's clock), nullptr when it has none
  // (the service then uses the poses of its `odom` command).
  virtual const hal::Odometry* odometry() const { return nullptr; }

  // The simulation's controls; nullptr on a board of real devices (the sim board provides them).
  virtual SimControls* sim_controls() { return nullptr; }
  // The replay's controls; nullptr unless the board replays a recording (the replay board).
  virtual ReplayControls* replay_controls() { return nullptr; }

  // Stops the devices and removes every temporary file the board made (the sim board's pty links
  // and their folder). The program calls it on every exit path, signals included; idempotent.
  virtual void shutdown() {}
};

}  // namespace hybridloc::firmware
