#include "hybridloc/hal/odometry.h"

#include <cmath>

#include "hybridloc/base/math.h"

namespace hybridloc::hal {
namespace {

// a wrapped into [-pi, pi).
double wrap_angle(double a) {
  double w = std::fmod(a + kPi, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  return w - kPi;
}

}  // namespace

OdometryBuffer::OdometryBuffer(std::uint64_t max_age_us) : max_age_us_(max_age_us) {}

const OdometryPose& OdometryBuffer::at(std::size_t i) const {
  return poses_[(first_ + i) % kOdometryBufferCapacity];
}

Status OdometryBuffer::push(const OdometryPose& p) {
  if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.theta_rad)) {
    return Status::kNonFiniteInput;
  }
  if (count_ > 0) {
    const std::size_t last = (first_ + count_ - 1) % kOdometryBufferCapacity;
    if (p.stamp_us < poses_[last].stamp_us) {
      ++refused_;
      return Status::kOutOfRange;
    }
    if (p.stamp_us == poses_[last].stamp_us) {
      poses_[last] = p;
      return Status::kOk;
    }
  }
  if (count_ == kOdometryBufferCapacity) {
    poses_[first_] = p;  // the oldest slot becomes the newest
    first_ = (first_ + 1) % kOdometryBufferCapacity;
    return Status::kOk;
  }
  poses_[(first_ + count_) % kOdometryBufferCapacity] = p;
  ++count_;
  return Status::kOk;
}

Status OdometryBuffer::pose_at(std::uint64_t stamp_us, OdometryPose* out) const {
  if (out == nullptr) return Status::kInvalidArgument;
  if (count_ == 0) return Status::kDeviceUnavailable;
  const OdometryPose& last = at(count_ - 1);
  if (stamp_us >= last.stamp_us) {
    if (max_age_us_ != 0 && stamp_us - last.stamp_us > max_age_us_) return Status::kOutOfRange;
    *out = last;
    return Status::kOk;
  }
  if (stamp_us < at(0).stamp_us) return Status::kOutOfRange;
  // The first pose with a stamp >= stamp_us: index hi in [1, count_ - 1].
  std::size_t lo = 0;
  std::size_t hi = count_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (at(mid).stamp_us < stamp_us) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const OdometryPose& a = at(lo);
  const OdometryPose& b = at(hi);
  if (a.stamp_us == stamp_us) {
    *out = a;
    return Status::kOk;
  }
  if (b.stamp_us == stamp_us) {
    *out = b;
    return Status::kOk;
  }
  const double t = static_cast<double>(stamp_us - a.stamp_us) / static_cast<double>(b.stamp_us - a.stamp_us);
  out->stamp_us = stamp_us;
  out->x_mm = a.x_mm + t * (b.x_mm - a.x_mm);
  out->y_mm = a.y_mm + t * (b.y_mm - a.y_mm);
  out->theta_rad = wrap_angle(a.theta_rad + t * wrap_angle(b.theta_rad - a.theta_rad));
  return Status::kOk;
}

void OdometryBuffer::clear() {
  first_ = 0;
  count_ = 0;
}

}  // namespace hybridloc::hal
