// The `replay` board: the devices deliver what an MCAP recording of the robot's walk holds
// (--recording FILE.mcap, docs/recording-format.md), so that a walk recorded on the robot can be
// localized on a laptop, again and again, with the same service. At start() the file is indexed
// (replay_recording.h: the node points and stations whose NodeMark is in the file, where their scans
// and views are); the robot stands at the first mark, and `replay_goto` (ReplayControls) puts it at
// another. There the lasers deliver the mark's recorded /scan, the pan/tilt reaches the recorded
// angles and the feature-level camera returns the recorded /hybridloc/features of the view nearest in
// pan (replay_devices.h). A recording that cannot be read leaves every device down and message() says
// why; the service goes on. Time: a stepped clock (pump() advances it). No heap: every object is in
// this file's static storage, messages are read with pread into fixed buffers.
#include <cstdio>
#include <cstring>

#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/board_registry.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/file_byte_source.h"
#include "replay_devices.h"
#include "replay_recording.h"

namespace hybridloc::firmware {
namespace {

inline constexpr std::size_t kReplayMessageCapacity = 256;  // message(), bytes incl. the zero

class ReplayBoard final : public Board, public ReplayControls {
 public:
  Status init(const BoardOptions& options, const char** error) {
    if (options.recording == nullptr || options.recording[0] == '\0') {
      *error = "the replay board needs --recording FILE.mcap";
      return Status::kInvalidArgument;
    }
    path_ = options.recording;
    geometry_.lasers.count = static_cast<std::uint8_t>(kReplayLaserUnits);
    for (std::size_t u = 0; u < kReplayLaserUnits; ++u) {
      geometry_.lasers.mounts[u] = hal::LaserMount{0.0, 0.0, 0.0};  // bearings are in the scans
      lasers_[u].bind(&scans_[u], &available_, &clock_);
    }
    camera_.bind(&recording_, &mark_);
    return Status::kOk;
  }

  const char* name() const override { return "replay"; }
  const char* message() const override { return goto_error_[0] != '\0' ? goto_error_ : state_; }
  ReplayControls* replay_controls() override { return this; }

  Status start() override {
    if (started_) return usable_ ? Status::kOk : Status::kDeviceUnavailable;
    started_ = true;
    if (source_.open(path_) != Status::kOk) {
      std::snprintf(state_, sizeof state_, "recording %.80s: cannot open: %.64s", path_,
                    std::strerror(source_.error_number()));
      return Status::kDeviceUnavailable;
    }
    const Status s = recording_.index(source_);
    if (s != Status::kOk && s != Status::kCapacityExceeded) {
      std::snprintf(state_, sizeof state_, "recording %.80s: %.140s", path_, recording_.reason());
      return Status::kDeviceUnavailable;
    }
    usable_ = true;
    const ReplayMarkEntry& first = recording_.mark(0);
    ReplayMark m;
    if (stand_at(first, &m) != Status::kOk) {
      usable_ = false;
      return Status::kDeviceUnavailable;
    }
    geometry_.directions = static_cast<std::uint8_t>(m.views > 0 && m.views <= 255 ? m.views : 8);
    const Span<const ReplayView> views = recording_.views(first);
    geometry_.tilt_rad = views.empty() ? 0.0 : views[0].tilt_rad;
    std::snprintf(state_, sizeof state_, "recording %.80s: %zu node points and stations%s%.100s", path_,
                  recording_.mark_count(), recording_.reason()[0] != '\0' ? "; " : "", recording_.reason());
    return Status::kOk;
  }

  Status goto_mark(const char* node, std::uint32_t station, ReplayMark* mark) override {
    goto_error_[0] = '\0';
    if (!usable_) return Status::kDeviceUnavailable;  // message() says why
    std::uint32_t stations = 0;
    const ReplayMarkEntry* e = recording_.find(node, station, &stations);
    if (e == nullptr && stations == 0) {
      std::snprintf(goto_error_, sizeof goto_error_, "no node '%.32s' in the recording", node);
      return Status::kOutOfRange;
    }
    if (e == nullptr) {
      std::snprintf(goto_error_, sizeof goto_error_,
                    "node '%.32s' has no station %u in the recording (%u of it)", node, station, stations);
      return Status::kOutOfRange;
    }
    return stand_at(*e, mark);
  }

  hal::PanTilt* pan_tilt() override { return usable_ ? &pan_tilt_ : nullptr; }
  hal::LaserScanner* laser(std::size_t unit) override {
    return unit < kReplayLaserUnits ? &lasers_[unit] : nullptr;
  }
  hal::StereoCamera* camera() override { return nullptr; }
  FeatureCamera* feature_camera() override { return &camera_; }
  const BoardGeometry& geometry() const override { return geometry_; }
  std::uint64_t now_us() const override { return clock_.now_us(); }
  void shutdown() override { source_.close(); }
  void pump(std::uint32_t ms) override {
    clock_.advance_us(static_cast<std::uint64_t>(ms == 0 ? 1 : ms) * 1000u);
  }

 private:
  // The devices deliver what was recorded at e.
  Status stand_at(const ReplayMarkEntry& e, ReplayMark* out) {
    hal::CdrLaserScan scan;
    std::uint32_t beams = 0;
    Status s = recording_.read_scan(e, &scan);
    if (s == Status::kOk) s = split_recorded_scan(scan, scans_, &beams);
    if (s != Status::kOk) {
      std::snprintf(goto_error_, sizeof goto_error_, "the scan of '%.15s' station %u cannot be read: %.64s",
                    e.node, e.station, status_message(s));
      return s;
    }
    mark_ = &e;
    available_ = true;
    pan_tilt_.set_views(recording_.views(e));
    std::uint32_t stations = 0;
    (void)recording_.find(e.node, e.station, &stations);
    out->node = e.node;
    out->station = e.station;
    out->stations = stations;
    out->views = e.views;
    out->scan_points = beams;
    out->stamp_ns = e.stamp_ns;
    return Status::kOk;
  }

  const char* path_ = "";
  BoardGeometry geometry_;
  char state_[kReplayMessageCapacity] = {};
  char goto_error_[kReplayMessageCapacity] = {};
  bool started_ = false;
  bool usable_ = false;
  hal::ManualClock clock_{1000000};
  hal::FileByteSource source_;
  ReplayRecording recording_;
  const ReplayMarkEntry* mark_ = nullptr;
  bool available_ = false;  // the lasers have a scan to deliver
  hal::LaserScan scans_[kReplayLaserUnits];
  ReplayLaser lasers_[kReplayLaserUnits];
  ReplayPanTilt pan_tilt_;
  ReplayFeatureCamera camera_;
};

Board* make_replay_board(const BoardOptions& options, const char** error) {
  static ReplayBoard board;
  static bool made = false;
  if (!made) {
    if (board.init(options, error) != Status::kOk) return nullptr;
    made = true;
  }
  return &board;
}

const BoardRegistration kReplayBoard("replay",
                                     "an MCAP recording of the robot's walk (--recording FILE.mcap)",
                                     &make_replay_board);

}  // namespace
}  // namespace hybridloc::firmware
