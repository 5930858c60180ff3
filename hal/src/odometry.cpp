#include "hybridloc/hal/odometry.h"

namespace hybridloc::hal {

// Stubs: implemented in the next commit.
OdometryBuffer::OdometryBuffer(std::uint64_t max_age_us) : max_age_us_(max_age_us) {}
Status OdometryBuffer::push(const OdometryPose&) {
  return Status::kInvalidArgument;
}
Status OdometryBuffer::pose_at(std::uint64_t, OdometryPose*) const {
  return Status::kDeviceUnavailable;
}
void OdometryBuffer::clear() {
  first_ = 0;
  count_ = 0;
}
const OdometryPose& OdometryBuffer::at(std::size_t i) const {
  return poses_[(first_ + i) % kOdometryBufferCapacity];
}

}  // namespace hybridloc::hal
