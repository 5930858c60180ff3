// answer_covariance (answer_covariance.h): two passes over the samples, the weighted means (the
// circular mean for the heading), then the weighted second moments about them.
#include "hybridloc/algo/answer_covariance.h"

#include <cmath>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::algo {

AnswerCovariance answer_covariance(const Map& map, std::uint16_t answer_node, std::uint16_t sample_node,
                                   const ParticleSnapshot* samples) {
  AnswerCovariance out;
  if (samples == nullptr) return out;
  Pose2 to_answer;  // the samples' node frame in the answer node's frame
  if (map.relative_pose(answer_node, sample_node, &to_answer) != Status::kOk) return out;
  auto sample_pose = [&](const Particle& p) {
    return compose(to_answer, Pose2{p.x_mm, p.y_mm, p.theta_rad});
  };
  double wsum = 0.0, mx = 0.0, my = 0.0, ms = 0.0, mc = 0.0;
  for (std::size_t i = 0; i < samples->count; ++i) {
    const Particle& p = samples->particles[i];
    if (p.node != sample_node) continue;
    const Pose2 q = sample_pose(p);
    wsum += p.weight;
    mx += p.weight * q.x_mm;
    my += p.weight * q.y_mm;
    ms += p.weight * std::sin(q.theta_rad);
    mc += p.weight * std::cos(q.theta_rad);
  }
  if (!(wsum > 0.0)) return out;
  mx /= wsum;
  my /= wsum;
  const double mt = std::atan2(ms, mc);
  for (std::size_t i = 0; i < samples->count; ++i) {
    const Particle& p = samples->particles[i];
    if (p.node != sample_node) continue;
    const Pose2 q = sample_pose(p);
    const double d[3] = {q.x_mm - mx, q.y_mm - my, wrap_angle_rad(q.theta_rad - mt)};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out.values[3 * r + c] += p.weight * d[r] * d[c];
    }
  }
  for (double& v : out.values) v /= wsum;
  out.valid = true;
  return out;
}

}  // namespace hybridloc::algo
