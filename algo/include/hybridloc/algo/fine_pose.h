// Stage 3, fine pose: a SIR particle filter over all candidate nodes at once
// (paper §III-C, eq. 6-12). Each sample carries its node; weights compare the
// node's grid image with the robot scan placed at the sample. The filter ends
// when every sample sits in one node and their spread is below D_threshold
// (eq. 11); the estimate is the weighted mean (eq. 12, circular mean for θ).
//
// Two variants:
//  - kPaper: eq. 6-12 as printed (binary grid overlap, fixed proposal noise B).
//  - kDefault: the same filter plus what measured better (see docs/decisions.md).
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

enum class FineVariant : std::uint8_t { kPaper, kDefault };

constexpr const char* fine_variant_name(FineVariant v) { return v == FineVariant::kPaper ? "paper" : "default"; }

struct FinePoseConfig {
  FineVariant variant = FineVariant::kDefault;
  double e_x_mm = 100.0;                       // process noise B (eq. 6-7)
  double e_y_mm = 100.0;
  double e_theta_rad = 5.0 * kPi / 180.0;
  double rho = 10.0;                           // initial spread factor (eq. 6)
  double K = 5.0;                              // weighting factor (eq. 8)
  double d_threshold_mm = 150.0;               // convergence radius (eq. 11)
  std::uint16_t samples = 200;                 // n_s, shared by all candidate nodes
  std::uint16_t max_iterations = 60;
  std::uint64_t seed = 1;
};

struct FineSeed {
  std::uint16_t node = 0;  // map node index
  Pose2 coarse;            // 2D coarse pose of {R} in {N}
};

struct Particle {
  float x_mm = 0.0f;
  float y_mm = 0.0f;
  float theta_rad = 0.0f;
  float weight = 0.0f;
  std::uint8_t node = 0;
};

// One iteration of the filter, for figures (Fig. 9).
struct ParticleSnapshot {
  std::uint16_t iteration = 0;
  std::uint16_t count = 0;
  Particle particles[kMaxParticles];
};

struct FinePoseResult {
  std::uint16_t node = 0;
  Pose2 pose;                 // {R} in {N}
  std::uint16_t iterations = 0;
  bool converged = false;
  float confidence = 0.0f;    // in [0, 1]: see docs/decisions.md
  std::uint16_t snapshots_written = 0;
};

class FinePoseEstimator {
 public:
  // `snapshots` may be empty. When it is shorter than the number of iterations,
  // the first ones are kept and the last slot always holds the final iteration.
  Status estimate(const Map& map, Span<const FineSeed> seeds, Span<const Point2> robot_scan_mm,
                  const FinePoseConfig& config, Span<ParticleSnapshot> snapshots, FinePoseResult* out);
};

}  // namespace hybridloc::algo
