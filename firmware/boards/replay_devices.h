// The replay board's devices: they deliver what a recording holds at the mark the robot stands at
// (replay_recording.h). The lasers: the mark's recorded merged 360° scan, cut into kMaxLasers units at
// the robot's origin (a LaserScan holds at most kLaserMaxBeams beams; the merger puts them together
// again). The pan/tilt: ready at once, it reaches the recorded angles of the view nearest in pan to
// the one asked. The camera: the recorded features of the view nearest in pan. No heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/math.h"
#include "hybridloc/firmware/board.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/laser_scanner.h"
#include "hybridloc/hal/pan_tilt.h"
#include "hybridloc/hal/ros2_cdr_reader.h"
#include "replay_recording.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kReplayLaserUnits = kMaxLasers;  // the recorded scan's pieces

// The view of `views` nearest in pan to pan_rad (angles compared the short way round); nullptr when
// there is none.
const ReplayView* nearest_view(Span<const ReplayView> views, double pan_rad);

// The recorded scan as kReplayLaserUnits laser scans at the robot's origin (mount 0, 0, 0): unit u
// holds the u-th quarter of the beams, each at its recorded bearing. Ranges outside [range_min,
// range_max] or not finite are kBeyondRange. A scan of more beams than the units hold is thinned
// evenly. Returns the beams with a range; kInvalidArgument for a scan without a positive increment.
Status split_recorded_scan(const hal::CdrLaserScan& scan, hal::LaserScan (&units)[kReplayLaserUnits],
                           std::uint32_t* valid_beams);

class ReplayLaser final : public hal::LaserScanner {
 public:
  void bind(const hal::LaserScan* scan, const bool* available, const hal::Clock* clock) {
    scan_ = scan;
    available_ = available;
    clock_ = clock;
  }
  Status start() override {
    status_ = *available_ ? Status::kOk : Status::kDeviceUnavailable;
    return status_;
  }
  Status read_scan(hal::LaserScan* scan, std::uint32_t timeout_ms) override;
  Status status() const override { return status_; }

 private:
  const hal::LaserScan* scan_ = nullptr;
  const bool* available_ = nullptr;
  const hal::Clock* clock_ = nullptr;
  std::uint32_t sequence_ = 0;
  Status status_ = Status::kDeviceUnavailable;
};

class ReplayPanTilt final : public hal::PanTilt {
 public:
  // The views of the mark the robot stands at (empty: none recorded there).
  void set_views(Span<const ReplayView> views) { views_ = views; }
  bool busy() const override { return false; }
  hal::AxisLimits limits(hal::PanTiltAxis axis) const override {
    return axis == hal::PanTiltAxis::kPan ? hal::AxisLimits{-kPi, kPi}
                                          : hal::AxisLimits{-kPi / 2.0, kPi / 2.0};
  }
  const hal::PanTiltStatus& status() const override { return status_; }

 private:
  Status do_enable() override;
  Status do_connect() override;
  Status do_disable() override;
  Status do_move_to(double pan_rad, double tilt_rad) override;
  Status do_home() override { return do_move_to(0.0, views_.empty() ? 0.0 : views_[0].tilt_rad); }
  Status do_service(std::uint32_t timeout_ms) override {
    (void)timeout_ms;
    return Status::kOk;
  }

  Span<const ReplayView> views_;
  hal::PanTiltStatus status_;
};

class ReplayFeatureCamera final : public FeatureCamera {
 public:
  void bind(ReplayRecording* recording, const ReplayMarkEntry* const* mark) {
    recording_ = recording;
    mark_ = mark;
  }
  Status features(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out) override;

 private:
  ReplayRecording* recording_ = nullptr;
  const ReplayMarkEntry* const* mark_ = nullptr;  // the board's current mark (null: none)
};

}  // namespace hybridloc::firmware
