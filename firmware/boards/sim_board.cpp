// The `sim` board: the firmware's real drivers against host_sim's simulated devices at their wire
// protocols, in one process. Pan/tilt: SocketCanBus + CanopenPanTilt over an AF_UNIX socketpair to two
// simulated CiA 402 drives (nodes 5 and 6) on a stepped clock (pump() advances it 1 ms a step). Lasers:
// Lms2xxScanner over TermiosSerialPort on two simulated LMS2xx units on pseudo-terminals, ranges ray
// cast from the world at the robot's true pose. Camera: host_sim's feature-level camera (the features
// a view direction sees, PCA descriptors with stereo 3D positions). The robot's true pose is set by
// place_robot() (the `sim_place` command); world = map frame for the built-in home.
// Fault injection (the `sim_fault` command): see inject_fault().
//
// The simulated devices are host code and use the heap; they run on their own threads (lasers) or
// inside AllocationCounterPause (drives, feature camera), so `allocations_after_boot` counts only
// what the firmware itself allocates.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hybridloc/firmware/allocation_counter.h"
#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/board_registry.h"
#include "hybridloc/hal/canopen_pan_tilt.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/lms2xx_scanner.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/hal/termios_serial_port.h"
#include "hybridloc/sim/sim_cia402_drive.h"
#include "hybridloc/sim/sim_lms2xx.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::firmware {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint8_t kPanNode = 5;
constexpr std::uint8_t kTiltNode = 6;
constexpr int kUnits = 2;

class SimFeatureCamera final : public FeatureCamera {
 public:
  void bind(const sim::Simulator* simulator, const algo::Pose2* pose, std::uint8_t directions) {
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
  std::uint8_t directions_ = 8;
  bool unplugged_ = false;
  algo::Rng rng_{20261215};
  std::vector<algo::Feature> features_;
  std::vector<sim::FeatureTruth> truth_;
};

class SimBoard final : public Board {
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
    if (world_.lasers.size() != kUnits || world_.nodes.empty()) {
      set_message("the sim board needs a world with two lasers and at least one node");
      *error = message_;
      return Status::kInvalidArgument;
    }
    sim_.emplace(world_);
    pose_ = world_.nodes[0].pose;
    for (int u = 0; u < kUnits; ++u) {
      const algo::Pose2& m = world_.lasers[static_cast<std::size_t>(u)].mount;
      geometry_.lasers.mounts[u] = hal::LaserMount{m.x_mm, m.y_mm, m.theta_rad};
    }
    geometry_.directions = static_cast<std::uint8_t>(world_.camera.directions);
    camera_.bind(&*sim_, &pose_, geometry_.directions);
    return Status::kOk;
  }

  const char* name() const override { return "sim"; }
  const char* message() const override { return message_; }
  bool simulated() const override { return true; }

  Status start() override {
    if (started_) return Status::kOk;
    started_ = true;
    AllocationCounterPause pause;
    // Pan/tilt: the drives behind a socketpair, stepped by pump().
    int fds[2] = {-1, -1};
    if (!sim::make_can_socketpair(fds) || bus_.adopt(fds[0]) != Status::kOk) {
      set_message("cannot make the simulated CAN socketpair");
      return Status::kIoError;
    }
    drives_ = std::make_unique<sim::SimCanBus>(fds[1]);
    sim::SimCia402Config pan, tilt;
    pan.node = kPanNode;
    tilt.node = kTiltNode;
    drives_->add_drive(pan);
    drives_->add_drive(tilt);
    drives_->power_on(clock_.now_us());
    hal::CanopenPanTiltConfig ptc;
    ptc.axes[0].limits = hal::AxisLimits{-kPi, kPi};  // the sim mount turns all the way round
    pan_tilt_.emplace(bus_, clock_, ptc);
    // Lasers: two simulated units on ptys, links in a private folder.
    char tmpl[] = "/tmp/hybridloc-fw-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      set_message("cannot make a folder for the simulated lasers' links");
      return Status::kIoError;
    }
    dir_ = tmpl;
    for (int u = 0; u < kUnits; ++u) {
      const algo::Pose2 mount = world_.lasers[static_cast<std::size_t>(u)].mount;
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

  ~SimBoard() override {
    AllocationCounterPause pause;
    for (int u = 0; u < kUnits; ++u) {
      scanners_[u].reset();
      ports_[u].reset();
      units_[u].reset();
      if (!links_[u].empty()) ::unlink(links_[u].c_str());
    }
    if (!dir_.empty()) ::rmdir(dir_.c_str());
  }

  hal::PanTilt* pan_tilt() override { return pan_tilt_ ? &*pan_tilt_ : nullptr; }
  hal::LaserScanner* laser(std::size_t unit) override {
    return unit < kUnits && scanners_[unit] ? &*scanners_[unit] : nullptr;
  }
  hal::StereoCamera* camera() override { return nullptr; }
  FeatureCamera* feature_camera() override { return &camera_; }
  const BoardGeometry& geometry() const override { return geometry_; }
  std::uint64_t now_us() const override { return clock_.now_us(); }

  void pump(std::uint32_t ms) override {
    for (std::uint32_t i = 0; i < (ms == 0 ? 1 : ms); ++i) {
      if (pan_tilt_) (void)pan_tilt_->service(0);
      {
        AllocationCounterPause pause;
        if (reboot_pending_ && drives_ && drives_->drive(kPanNode) != nullptr &&
            drives_->drive(kPanNode)->counters().set_points >= reboot_after_set_points_) {
          drives_->drive(kPanNode)->reboot(clock_.now_us());
          reboot_pending_ = false;
        }
        if (drives_) drives_->step(clock_.now_us());
      }
      clock_.advance_us(1000);
    }
  }

  Status place_robot(double x_mm, double y_mm, double theta_rad) override {
    if (!(x_mm >= 0.0 && x_mm <= world_.width_mm && y_mm >= 0.0 && y_mm <= world_.height_mm)) {
      set_message("the pose is outside the world");
      return Status::kOutOfRange;
    }
    std::lock_guard<std::mutex> lock(pose_mutex_);
    pose_ = algo::Pose2{x_mm, y_mm, theta_rad};
    message_[0] = '\0';
    return Status::kOk;
  }

  // "reboot_pan_mid_sweep": the pan drive reboots when the next sweep's third move is commanded;
  // "unplug_laser_back" / "replug_laser_back", "unplug_camera" / "replug_camera".
  Status inject_fault(const char* fault) override {
    AllocationCounterPause pause;
    if (std::strcmp(fault, "reboot_pan_mid_sweep") == 0 && drives_) {
      reboot_after_set_points_ = drives_->drive(kPanNode)->counters().set_points + 3;
      reboot_pending_ = true;
    } else if (std::strcmp(fault, "unplug_laser_back") == 0 && units_[1]) {
      units_[1]->disconnect();
    } else if (std::strcmp(fault, "replug_laser_back") == 0 && units_[1]) {
      return units_[1]->replug();
    } else if (std::strcmp(fault, "unplug_camera") == 0) {
      camera_.set_unplugged(true);
    } else if (std::strcmp(fault, "replug_camera") == 0) {
      camera_.set_unplugged(false);
    } else {
      return Status::kInvalidArgument;
    }
    return Status::kOk;
  }

 private:
  sim::World world_;
  std::optional<sim::Simulator> sim_;
  mutable std::mutex pose_mutex_;
  algo::Pose2 pose_;
  BoardGeometry geometry_;
  void set_message(const char* text) { std::snprintf(message_, sizeof message_, "%s", text); }

  char message_[256] = {};  // fixed: set while serving, so no heap
  bool started_ = false;

  hal::ManualClock clock_{1000000};  // the drives' stepped time
  hal::SocketCanBus bus_;
  std::unique_ptr<sim::SimCanBus> drives_;
  std::optional<hal::CanopenPanTilt> pan_tilt_;
  bool reboot_pending_ = false;
  std::uint32_t reboot_after_set_points_ = 0;

  hal::MonotonicClock laser_clock_;  // the simulated lasers run in real time on their threads
  std::string dir_;
  std::string links_[kUnits];
  std::optional<sim::SimLms2xx> units_[kUnits];
  std::optional<hal::TermiosSerialPort> ports_[kUnits];
  std::optional<hal::Lms2xxScanner> scanners_[kUnits];

  SimFeatureCamera camera_;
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
