// The `sim` board: the firmware's real drivers against host_sim's simulated devices at their wire
// protocols, in one process. Pan/tilt: SocketCanBus + CanopenPanTilt over an AF_UNIX socketpair to two
// simulated CiA 402 drives (nodes 5 and 6) on a stepped clock (pump() advances it 1 ms a step). Lasers:
// Lms2xxScanner over TermiosSerialPort on two simulated LMS2xx units on pseudo-terminals, ranges ray
// cast from the world at the robot's true pose. Camera (--sim-camera): `rendered` (the default) renders
// the stereo pair the camera sees at the robot's pose and the pan drive's position and delivers it as
// a simulated UVC device (SimV4l2Device) to the real V4l2StereoCamera driver, so the service runs its
// image path (capture, PCA-SIFT, stereo depth); `features` is host_sim's feature-level camera (the
// features a view direction sees, made-up descriptors). The map must come from the same camera:
// `hybridloc-map build --camera rendered|features`. The robot's true pose is set by place_robot()
// (SimControls, the `sim_place` command); world = map frame for the built-in home.
// Fault injection (SimControls, the `sim_fault` command): see inject_fault().
//
// The simulated devices are host code and use the heap; they run on their own threads (lasers) or
// inside AllocationCounterPause (drives, feature camera), so `allocations_after_boot` counts only
// what the firmware itself allocates.
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hybridloc/base/math.h"
#include "hybridloc/firmware/allocation_counter.h"
#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/board_registry.h"
#include "hybridloc/hal/canopen_pan_tilt.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/lms2xx_scanner.h"
#include "hybridloc/hal/odometry.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/hal/termios_serial_port.h"
#include "hybridloc/hal/v4l2_stereo_camera.h"
#include "hybridloc/sim/rendered_frame_source.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/sim_cia402_drive.h"
#include "hybridloc/sim/sim_lms2xx.h"
#include "hybridloc/sim/sim_stereo_camera.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"
#include "sim_pan_tilt.h"

namespace hybridloc::firmware {
namespace {

// The CPU time of the calling thread, microseconds.
std::uint64_t thread_cpu_us() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0;
  return static_cast<std::uint64_t>(t.tv_sec) * 1000000u + static_cast<std::uint64_t>(t.tv_nsec) / 1000u;
}

// Adds the CPU time of its scope (the simulated world's work in the service's thread) to a total.
class SimulatedCpu {
 public:
  explicit SimulatedCpu(std::uint64_t* total_us) : total_us_(total_us), start_us_(thread_cpu_us()) {}
  ~SimulatedCpu() { *total_us_ += thread_cpu_us() - start_us_; }
  SimulatedCpu(const SimulatedCpu&) = delete;
  SimulatedCpu& operator=(const SimulatedCpu&) = delete;

 private:
  std::uint64_t* total_us_;
  std::uint64_t start_us_;
};

class SimFeatureCamera final : public FeatureCamera {
 public:
  void bind(const sim::Simulator* simulator, const algo::Pose2* pose, std::uint8_t directions,
            std::uint64_t* simulated_cpu_us) {
    cpu_us_ = simulated_cpu_us;
    sim_ = simulator;
    pose_ = pose;
    directions_ = directions == 0 ? 1 : directions;
  }
  void set_unplugged(bool unplugged) { unplugged_ = unplugged; }
  bool unplugged() const { return unplugged_; }

  Status features(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out) override {
    (void)tilt_rad;  // the feature-level camera looks level
    if (unplugged_) return Status::kDeviceUnavailable;
    const double step = 2.0 * kPi / directions_;
    long k = std::lround(pan_rad / step) % directions_;
    if (k < 0) k += directions_;
    AllocationCounterPause pause;  // the simulated world, not the firmware
    const SimulatedCpu cpu(cpu_us_);
    features_ = sim_->observe_features(*pose_, rng_, &truth_);
    Status s = Status::kOk;
    for (std::size_t i = 0; i < features_.size(); ++i) {
      if (truth_[i].direction != k) continue;
      if (out.push_back(features_[i]) != Status::kOk) s = Status::kCapacityExceeded;
    }
    return s;
  }

 private:
  const sim::Simulator* sim_ = nullptr;
  const algo::Pose2* pose_ = nullptr;
  std::uint64_t* cpu_us_ = nullptr;
  std::uint8_t directions_ = 8;
  bool unplugged_ = false;
  algo::Rng rng_{20261215};
  std::vector<algo::Feature> features_;
  std::vector<sim::FeatureTruth> truth_;
};

// The rendered camera's pictures: the view at the robot's true pose and the direction nearest to where
// the simulated pan drive really points; every frame gets new gray noise.
class PanFollowingSource final : public sim::SimFrameSource {
 public:
  PanFollowingSource(const sim::Renderer& renderer, std::function<algo::Pose2()> pose,
                     std::function<double()> pan_rad, int directions, std::uint64_t* simulated_cpu_us)
      : cpu_us_(simulated_cpu_us),
        source_(renderer),
        pose_(std::move(pose)),
        pan_rad_(std::move(pan_rad)),
        directions_(directions < 1 ? 1 : directions) {}

  Status fill(std::uint32_t index, hal::GrayImageRef& left, hal::GrayImageRef& right) override {
    AllocationCounterPause pause;  // the simulated world, not the firmware
    const SimulatedCpu cpu(cpu_us_);
    const double step = 2.0 * kPi / directions_;
    long k = std::lround(pan_rad_() / step) % directions_;
    if (k < 0) k += directions_;
    source_.set_view(pose_(), static_cast<int>(k), 20261215u + index);
    return source_.fill(index, left, right);
  }

 private:
  std::uint64_t* cpu_us_;
  sim::RenderedFrameSource source_;
  std::function<algo::Pose2()> pose_;
  std::function<double()> pan_rad_;
  int directions_;
};

class SimBoard final : public Board, public SimControls {
 public:
  Status init(const BoardOptions& options, const char** error) {
    std::string why;
    const char* w = options.sim_world;
    if (w == nullptr || std::strcmp(w, "home") == 0) {
      world_ = sim::builtin_home();
    } else if (!sim::load_world(w, &world_, &why)) {
      set_message(why.c_str());
      *error = message_;
      return Status::kParseError;
    }
    if (world_.lasers.empty() || world_.lasers.size() > kMaxLasers || world_.nodes.empty()) {
      set_message("the sim board needs a world with one to four lasers and at least one node");
      *error = message_;
      return Status::kInvalidArgument;
    }
    sim_.emplace(world_);
    pose_ = world_.nodes[0].pose;
    geometry_.lasers.count = static_cast<std::uint8_t>(world_.lasers.size());
    for (std::size_t u = 0; u < world_.lasers.size(); ++u) {
      const algo::Pose2& m = world_.lasers[u].mount;
      geometry_.lasers.mounts[u] = hal::LaserMount{m.x_mm, m.y_mm, m.theta_rad};
    }
    geometry_.directions = static_cast<std::uint8_t>(world_.camera.directions);
    camera_.bind(&*sim_, &pose_, geometry_.directions, &simulated_cpu_us_);
    const char* c = options.sim_camera;
    if (c == nullptr || std::strcmp(c, "rendered") == 0) {
      rendered_ = true;
    } else if (std::strcmp(c, "features") != 0) {
      set_message("--sim-camera needs rendered or features");
      *error = message_;
      return Status::kInvalidArgument;
    }
    const sim::CameraSpec& cam = world_.camera;
    geometry_.camera.mount.height_mm = cam.height_mm;
    geometry_.camera.rectified.focal_px = cam.focal_px;
    geometry_.camera.rectified.cx_px = cam.cx_px;
    geometry_.camera.rectified.cy_px = cam.cy_px;
    geometry_.camera.rectified.baseline_mm = cam.baseline_mm;
    geometry_.camera.max_range_mm = static_cast<float>(cam.max_range_mm);
    if (rendered_) return init_rendered_camera(error);
    return Status::kOk;
  }

  const char* name() const override { return "sim"; }
  const char* message() const override { return message_; }
  SimControls* sim_controls() override { return this; }

  Status start() override {
    if (started_) return Status::kOk;
    started_ = true;
    AllocationCounterPause pause;
    // Pan/tilt: the drives behind a socketpair, stepped by pump().
    SimPanTiltError wiring = SimPanTiltError::kNone;
    drives_ = wire_sim_pan_tilt(bus_, clock_.now_us(), &wiring);
    if (!drives_) {
      set_message("cannot make the simulated CAN socketpair");
      return Status::kIoError;
    }
    hal::CanopenPanTiltConfig ptc;
    ptc.axes[0].limits = hal::AxisLimits{-kPi, kPi};  // the sim mount turns all the way round
    ptc.axes[0].counts_per_rad = kCountsPerRad;
    pan_tilt_.emplace(bus_, clock_, ptc);
    // Lasers: the world's simulated units on ptys, links in a private folder.
    char tmpl[] = "/tmp/hybridloc-fw-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      set_message("cannot make a folder for the simulated lasers' links");
      return Status::kIoError;
    }
    dir_ = tmpl;
    odometry_truth_ = pose_;  // the odometry starts at zero where the robot boots
    (void)odometry_.push(hal::OdometryPose{clock_.now_us(), 0.0, 0.0, 0.0});
    return start_lasers();
  }

  ~SimBoard() override { shutdown(); }

  // The simulated lasers stop (their threads end), their links and the folder are removed.
  void shutdown() override {
    AllocationCounterPause pause;
    for (std::size_t u = 0; u < kMaxLasers; ++u) {
      scanners_[u].reset();
      ports_[u].reset();
      units_[u].reset();
      if (!links_[u].empty()) ::unlink(links_[u].c_str());
      links_[u].clear();
    }
    if (!dir_.empty()) ::rmdir(dir_.c_str());
    dir_.clear();
  }

  hal::PanTilt* pan_tilt() override { return pan_tilt_ ? &*pan_tilt_ : nullptr; }
  hal::LaserScanner* laser(std::size_t unit) override {
    return unit < kMaxLasers && scanners_[unit] ? &*scanners_[unit] : nullptr;
  }
  hal::StereoCamera* camera() override { return rendered_ ? &*v4l2_camera_ : nullptr; }
  FeatureCamera* feature_camera() override { return rendered_ ? nullptr : &camera_; }
  const BoardGeometry& geometry() const override { return geometry_; }
  std::uint64_t now_us() const override { return clock_.now_us(); }
  const hal::Odometry* odometry() const override { return &odometry_; }
  std::uint64_t simulated_cpu_us() const override { return simulated_cpu_us_; }

  void pump(std::uint32_t ms) override {
    for (std::uint32_t i = 0; i < (ms == 0 ? 1 : ms); ++i) {
      if (pan_tilt_) (void)pan_tilt_->service(0);
      {
        AllocationCounterPause pause;
        const SimulatedCpu cpu(&simulated_cpu_us_);
        if (reboot_pending_ && drives_ && drives_->drive(kSimPanNode) != nullptr &&
            drives_->drive(kSimPanNode)->counters().set_points >= reboot_after_set_points_) {
          drives_->drive(kSimPanNode)->reboot(clock_.now_us());
          reboot_pending_ = false;
        }
        if (drives_) drives_->step(clock_.now_us());
      }
      clock_.advance_us(1000);
    }
  }

  // Refuses, by name, a pose the robot cannot stand at: outside the world's bounds, inside an obstacle
  // (a wall, a piece of furniture) or a person. The robot stays where it was.
  Status place_robot(double x_mm, double y_mm, double theta_rad) override {
    if (!(x_mm >= 0.0 && x_mm <= world_.width_mm && y_mm >= 0.0 && y_mm <= world_.height_mm)) {
      std::snprintf(message_, sizeof message_,
                    "(%.1f, %.1f): the pose is outside the world's free space (0 .. %.0f x 0 .. %.0f mm)",
                    x_mm, y_mm, world_.width_mm, world_.height_mm);
      return Status::kOutOfRange;
    }
    const sim::Vec2 p{x_mm, y_mm};
    for (const sim::Obstacle& o : world_.obstacles) {
      if (o.shape.contains(p)) {
        std::snprintf(message_, sizeof message_, "(%.1f, %.1f) is inside an obstacle ('%.64s')", x_mm, y_mm,
                      o.name.c_str());
        return Status::kOutOfRange;
      }
    }
    for (const sim::PersonSpec& person : world_.people) {
      if (std::hypot(x_mm - person.x_mm, y_mm - person.y_mm) < person.radius_mm) {
        std::snprintf(message_, sizeof message_, "(%.1f, %.1f) is inside a person", x_mm, y_mm);
        return Status::kOutOfRange;
      }
    }
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      pose_ = algo::Pose2{x_mm, y_mm, theta_rad};
    }
    drive_odometry(algo::Pose2{x_mm, y_mm, theta_rad});
    message_[0] = '\0';
    return Status::kOk;
  }

  // "reboot_pan_mid_sweep": the pan drive reboots when the next sweep's third move is commanded;
  // "unplug_laser_back" / "replug_laser_back", "unplug_camera" / "replug_camera".
  Status inject_fault(const char* fault) override {
    AllocationCounterPause pause;
    if (std::strcmp(fault, "reboot_pan_mid_sweep") == 0 && drives_) {
      reboot_after_set_points_ = drives_->drive(kSimPanNode)->counters().set_points + 3;
      reboot_pending_ = true;
    } else if (std::strcmp(fault, "unplug_laser_back") == 0 && units_[1]) {
      units_[1]->disconnect();
    } else if (std::strcmp(fault, "replug_laser_back") == 0 && units_[1]) {
      return units_[1]->replug();
    } else if (std::strcmp(fault, "unplug_camera") == 0) {
      camera_.set_unplugged(true);
      if (device_) device_->unplug();
    } else if (std::strcmp(fault, "replug_camera") == 0) {
      camera_.set_unplugged(false);
      if (device_) device_->replug();
    } else {
      return Status::kInvalidArgument;
    }
    return Status::kOk;
  }

 private:
  // The drifting odometry: the true step from the last pose with the noise of the simulator's mapper
  // walk (sim::MapperWalkOptions), integrated and stamped with the board's clock.
  void drive_odometry(const algo::Pose2& truth) {
    const sim::MapperWalkOptions noise;
    const algo::Pose2 step = algo::compose(algo::inverse(odometry_truth_), truth);
    const double d = std::hypot(step.x_mm, step.y_mm);
    const double s_xy = d * noise.odometry_trans_per_mm + 2.0;
    const double s_th = noise.odometry_rot_rad + d * noise.odometry_rot_per_mm +
                        std::fabs(step.theta_rad) * noise.odometry_rot_per_rad;
    const algo::Pose2 noisy{step.x_mm + odometry_rng_.normal(0.0, s_xy),
                            step.y_mm + odometry_rng_.normal(0.0, s_xy),
                            algo::wrap_angle_rad(step.theta_rad + odometry_rng_.normal(0.0, s_th))};
    odometry_pose_ = algo::compose(odometry_pose_, noisy);
    odometry_truth_ = truth;
    (void)odometry_.push(hal::OdometryPose{clock_.now_us(), odometry_pose_.x_mm, odometry_pose_.y_mm,
                                           odometry_pose_.theta_rad});
  }

  // The simulated units on ptys (links in the board's folder), one per world laser, and their drivers.
  Status start_lasers() {
    for (std::size_t u = 0; u < world_.lasers.size(); ++u) {
      const algo::Pose2 mount = world_.lasers[u].mount;
      links_[u] = dir_ + "/ttyLMS" + std::to_string(u);
      sim::SimLms2xxConfig c;
      c.link_path = links_[u];
      c.scan_period_us = 13333;
      c.ranges = sim::simulator_range_source(
          *sim_,
          [this]() {
            std::lock_guard<std::mutex> lock(pose_mutex_);
            return pose_;
          },
          mount);
      units_[u].emplace(c);
      if (units_[u]->start() != Status::kOk) {
        set_message("cannot start a simulated laser");
        return Status::kIoError;
      }
      hal::Lms2xxConfig lc;
      lc.path = links_[u].c_str();
      lc.reply_timeout_ms = 300;
      // 38400 baud, not the robot's 500000: qemu-user (which runs the aarch64 binary in CI) cannot
      // translate B500000 in its termios calls, and a pty does not care about the speed.
      lc.target_baud = 38400;
      ports_[u].emplace();
      scanners_[u].emplace(*ports_[u], laser_clock_, lc);
    }
    return Status::kOk;
  }

  Status init_rendered_camera(const char** error) {
    std::string why;
    if (!sim::load_textures(world_, "", &textures_, &why)) {
      set_message(why.c_str());
      *error = message_;
      return Status::kDeviceUnavailable;
    }
    const sim::CameraSpec& cam = world_.camera;
    renderer_.emplace(world_, textures_);
    source_.emplace(
        *renderer_,
        [this]() {
          std::lock_guard<std::mutex> lock(pose_mutex_);
          return pose_;
        },
        [this]() {
          const sim::SimCia402Drive* d = drives_ ? drives_->drive(kSimPanNode) : nullptr;
          return d != nullptr ? d->position() / kCountsPerRad : 0.0;
        },
        cam.directions, &simulated_cpu_us_);
    sim::SimV4l2Config dc;
    dc.path = kCameraPath;
    dc.width_px = static_cast<std::uint32_t>(2 * cam.image_width_px);
    dc.height_px = static_cast<std::uint32_t>(cam.image_height_px);
    device_.emplace(dc, *source_);
    hal::V4l2CameraConfig vc;
    vc.device_path = kCameraPath;
    vc.width_px = dc.width_px;
    vc.height_px = dc.height_px;
    v4l2_camera_.emplace(*device_, laser_clock_, vc);
    return Status::kOk;
  }

  static constexpr const char* kCameraPath = "/dev/video-sim";
  static constexpr double kCountsPerRad = 10000.0;  // the pan axis' scale (CanopenAxisConfig default)

  sim::World world_;
  std::optional<sim::Simulator> sim_;
  mutable std::mutex pose_mutex_;
  algo::Pose2 pose_;
  BoardGeometry geometry_;
  void set_message(const char* text) { std::snprintf(message_, sizeof message_, "%s", text); }

  char message_[256] = {};              // fixed: set while serving, so no heap
  std::uint64_t simulated_cpu_us_ = 0;  // the simulated cameras' CPU time in the service's thread
  bool started_ = false;

  hal::ManualClock clock_{1000000};  // the drives' stepped time
  hal::SocketCanBus bus_;
  std::unique_ptr<sim::SimCanBus> drives_;
  std::optional<hal::CanopenPanTilt> pan_tilt_;
  bool reboot_pending_ = false;
  std::uint32_t reboot_after_set_points_ = 0;

  hal::OdometryBuffer odometry_;
  algo::Pose2 odometry_pose_;   // odom frame
  algo::Pose2 odometry_truth_;  // the true pose of the last odometry step
  algo::Rng odometry_rng_{20261222};

  hal::MonotonicClock laser_clock_;  // the simulated lasers run in real time on their threads
  std::string dir_;
  std::string links_[kMaxLasers];
  std::optional<sim::SimLms2xx> units_[kMaxLasers];
  std::optional<hal::TermiosSerialPort> ports_[kMaxLasers];
  std::optional<hal::Lms2xxScanner> scanners_[kMaxLasers];

  SimFeatureCamera camera_;
  bool rendered_ = false;
  sim::TextureSet textures_;
  std::optional<sim::Renderer> renderer_;
  std::optional<PanFollowingSource> source_;
  std::optional<sim::SimV4l2Device> device_;
  std::optional<hal::V4l2StereoCamera> v4l2_camera_;
};

Board* make_sim_board(const BoardOptions& options, const char** error) {
  static std::optional<SimBoard> board;
  if (!board) {
    AllocationCounterPause pause;
    board.emplace();
    if (board->init(options, error) != Status::kOk) {
      board.reset();
      return nullptr;
    }
  }
  return &*board;
}

const BoardRegistration kSimBoard("sim", "simulated devices at their wire protocols in a host_sim world",
                                  &make_sim_board);

}  // namespace
}  // namespace hybridloc::firmware
