// The answer's uncertainty: the weighted covariance of the filter's final samples, in the answer
// node's frame. After a hand-over the samples are in the node they converged in (not the answer's):
// they are carried into the answer node's frame through the map's arcs. Units mm, mm, rad; the
// heading's mean is the circular mean and its deviations are wrapped into (-pi, pi].
#pragma once

#include <cstdint>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/map_model.h"

namespace hybridloc::algo {

struct AnswerCovariance {
  bool valid = false;     // false: no samples (none written, none in the node, zero weight, no arcs)
  double values[9] = {};  // row-major over (x_mm, y_mm, theta_rad); all 0 when not valid
};

// The samples of `samples` that are in `sample_node` (the others are ignored), with their weights,
// as poses in `answer_node`'s frame. `samples` null: no samples were written (not valid).
AnswerCovariance answer_covariance(const Map& map, std::uint16_t answer_node, std::uint16_t sample_node,
                                   const ParticleSnapshot* samples);

}  // namespace hybridloc::algo
