// Odometry: the robot's pose in the odometry frame (odom -> base_link) at a time stamp, from the base
// controller (the service's `odom` command), the sim board's drifting odometry, or none at all.
// OdometryBuffer keeps the last kOdometryBufferCapacity poses and answers a pose at any stamp between
// them by interpolation. Pure: no clock, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"

namespace hybridloc::hal {

struct OdometryPose {
  std::uint64_t stamp_us = 0;  // the board's clock (now_us())
  double x_mm = 0.0;           // odom frame
  double y_mm = 0.0;
  double theta_rad = 0.0;
};

// A source of odometry poses (odom frame -> base_link).
class Odometry {
 public:
  // The pose at `stamp_us`. kDeviceUnavailable: no pose yet; kOutOfRange: the source cannot answer for
  // that stamp (before its first pose, or after its last by more than it may hold). `out` is written
  // only on kOk.
  virtual Status pose_at(std::uint64_t stamp_us, OdometryPose* out) const = 0;

 protected:
  ~Odometry() = default;
};

inline constexpr std::size_t kOdometryBufferCapacity = 256;  // poses kept (the oldest is dropped)

// Fed pose by pose, in time order (the `odom` command, the sim board).
class OdometryBuffer final : public Odometry {
 public:
  // max_age_us: how long after the last pose that pose still answers; 0: for ever.
  explicit OdometryBuffer(std::uint64_t max_age_us = 0);

  // kNonFiniteInput for a NaN or infinite coordinate; kOutOfRange (and counted in refused()) for a
  // stamp older than the last pose's. A pose with the last pose's stamp replaces it. When full, the
  // oldest pose is dropped.
  Status push(const OdometryPose& p);

  // Between two poses: interpolated linearly in x, y and in theta the short way round (result in
  // [-pi, pi)); out->stamp_us = stamp_us. At a pose's stamp: that pose. After the last pose: the last
  // (out->stamp_us its own stamp) when stamp_us - last <= max_age_us (or max_age_us is 0), else
  // kOutOfRange. Before the first: kOutOfRange. Empty: kDeviceUnavailable.
  Status pose_at(std::uint64_t stamp_us, OdometryPose* out) const override;

  std::size_t size() const { return count_; }
  std::uint32_t refused() const { return refused_; }  // pushes refused as out of order
  std::uint64_t max_age_us() const { return max_age_us_; }
  // Drops every pose; refused() stays.
  void clear();

 private:
  const OdometryPose& at(std::size_t i) const;  // i-th oldest pose, i < count_

  OdometryPose poses_[kOdometryBufferCapacity] = {};
  std::size_t first_ = 0;  // index of the oldest pose in poses_
  std::size_t count_ = 0;
  std::uint32_t refused_ = 0;
  std::uint64_t max_age_us_ = 0;
};

}  // namespace hybridloc::hal
