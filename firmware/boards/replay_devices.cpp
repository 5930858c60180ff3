#include "replay_devices.h"

#include <cmath>
#include <cstdio>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::firmware {

const ReplayView* nearest_view(Span<const ReplayView> views, double pan_rad) {
  const ReplayView* best = nullptr;
  double best_d = 0.0;
  for (const ReplayView& v : views) {
    const double d = std::fabs(algo::wrap_angle_rad(v.pan_rad - pan_rad));
    if (best == nullptr || d < best_d) {
      best = &v;
      best_d = d;
    }
  }
  return best;
}

Status split_recorded_scan(const hal::CdrLaserScan& scan, hal::LaserScan (&units)[kReplayLaserUnits],
                           std::uint32_t* valid_beams) {
  *valid_beams = 0;
  for (hal::LaserScan& u : units) u = hal::LaserScan();
  const double inc = scan.angle_increment_rad;
  if (!(inc > 0.0) || !std::isfinite(scan.angle_min_rad)) return Status::kInvalidArgument;
  const std::size_t count = scan.ranges_m.size();
  constexpr std::size_t kHeld = kReplayLaserUnits * hal::kLaserMaxBeams;
  const std::size_t stride = count <= kHeld ? 1 : (count + kHeld - 1) / kHeld;
  const std::size_t kept = (count + stride - 1) / stride;
  const std::size_t per_unit = (kept + kReplayLaserUnits - 1) / kReplayLaserUnits;
  for (std::size_t u = 0; u < kReplayLaserUnits; ++u) {
    units[u].first_angle_rad = scan.angle_min_rad + static_cast<double>(u * per_unit * stride) * inc;
    units[u].step_rad = static_cast<double>(stride) * inc;
  }
  for (std::size_t k = 0; k < kept; ++k) {
    hal::LaserScan& unit = units[k / per_unit];
    const std::uint16_t beam = unit.count++;
    const float r = scan.ranges_m[k * stride];
    const bool valid = std::isfinite(r) && r > 0.0f && r >= scan.range_min_m &&
                       (scan.range_max_m <= 0.0f || r <= scan.range_max_m);
    unit.range_mm[beam] =
        valid ? static_cast<std::uint32_t>(std::lround(static_cast<double>(r) * 1000.0)) : 0u;
    unit.code[beam] = valid ? hal::BeamCode::kValid : hal::BeamCode::kBeyondRange;
    if (valid) ++*valid_beams;
  }
  return Status::kOk;
}

Status ReplayLaser::read_scan(hal::LaserScan* scan, std::uint32_t timeout_ms) {
  (void)timeout_ms;  // a recorded scan is there at once
  if (scan == nullptr) return Status::kInvalidArgument;
  if (!*available_) {
    status_ = Status::kDeviceUnavailable;
    return status_;
  }
  *scan = *scan_;
  scan->stamp_us = clock_->now_us();
  scan->sequence = ++sequence_;
  status_ = Status::kOk;
  return status_;
}

Status ReplayPanTilt::do_enable() {
  status_.state = hal::PanTiltState::kReady;
  status_.error = Status::kOk;
  status_.message[0] = '\0';
  for (hal::PanTiltAxisStatus& a : status_.axes) a.link_ok = true;
  ++status_.counters.bring_ups;
  return Status::kOk;
}

Status ReplayPanTilt::do_connect() {
  if (status_.state != hal::PanTiltState::kReady) status_.state = hal::PanTiltState::kDisabled;
  for (hal::PanTiltAxisStatus& a : status_.axes) a.link_ok = true;
  return Status::kOk;
}

Status ReplayPanTilt::do_disable() {
  status_.state = hal::PanTiltState::kDisabled;
  return Status::kOk;
}

// The recorded angles of the view nearest in pan when it is within half a direction step of the
// target (the mount reached them when the walk was recorded), else the target itself.
Status ReplayPanTilt::do_move_to(double pan_rad, double tilt_rad) {
  if (status_.state != hal::PanTiltState::kReady) return Status::kDeviceUnavailable;
  double pan = pan_rad, tilt = tilt_rad;
  const ReplayView* v = nearest_view(views_, pan_rad);
  const double half_step = views_.empty() ? 0.0 : kPi / static_cast<double>(views_.size());
  if (v != nullptr && std::fabs(algo::wrap_angle_rad(v->pan_rad - pan_rad)) <= half_step) {
    pan = v->pan_rad;
    tilt = v->tilt_rad;
  }
  status_.axes[0].position_rad = pan;
  status_.axes[1].position_rad = tilt;
  status_.counters.moves_done += 2;
  return Status::kOk;
}

Status ReplayFeatureCamera::features(double pan_rad, double tilt_rad, VectorRef<algo::Feature>& out) {
  (void)tilt_rad;  // the views of one mark differ in pan
  const ReplayMarkEntry* mark = *mark_;
  if (mark == nullptr) return Status::kDeviceUnavailable;
  const ReplayView* v = nearest_view(recording_->views(*mark), pan_rad);
  if (v == nullptr) return Status::kOk;  // no view recorded there: nothing seen
  return recording_->read_features(*v, out);
}

}  // namespace hybridloc::firmware
