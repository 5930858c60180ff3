// Stage 3, fine pose: a SIR particle filter over all candidate nodes at once
// (paper §III-C, eq. 6-12). Each sample carries its node; weights compare the
// node's grid image with the robot scan placed at the sample. The filter ends
// when every sample sits in one node and their spread is below D_threshold
// (eq. 11); the estimate is the weighted mean (eq. 12, circular mean for θ).
//
// Two variants (docs/fine_pose.md gives the decisions and the measured numbers):
//  - kPaper: eq. 6-12 as printed (binary grid overlap counted once per cell,
//    multinomial selection with one u per sample, fixed proposal noise B).
//  - kDefault: the same filter with a smooth likelihood-field weight on the
//    nearest-point field, systematic selection, a proposal noise and a kernel
//    annealed with the sample spread, then a robust Gauss-Newton point-to-line
//    refinement of the estimate on the chosen node.
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/grid_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/algo/tuning.h"
#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

enum class FineVariant : std::uint8_t { kPaper, kDefault };

constexpr const char* fine_variant_name(FineVariant v) {
  return v == FineVariant::kPaper ? "paper" : "default";
}

struct FinePoseConfig {
  FineVariant variant = FineVariant::kDefault;
  double e_x_mm = 100.0;  // process noise B (eq. 6-7)
  double e_y_mm = 100.0;
  double e_theta_rad = 5.0 * kPi / 180.0;
  double rho = 10.0;                  // initial spread factor (eq. 6), kPaper
  double K = 5.0;                     // weighting factor (eq. 8), kPaper
  double d_threshold_mm = 150.0;      // convergence radius (eq. 11), kPaper
  std::uint16_t samples = 200;        // n_s, shared by all candidate nodes
  std::uint16_t max_iterations = 60;  // in [1, kMaxFineIterations]
  std::uint64_t seed = 1;
  // kDefault only. Its initial spread rho * B is sized for coarse poses within ~300 mm / 15°.
  double default_rho = 2.0;
  double default_K = 10.0;               // weighting factor of the likelihood score
  double default_d_threshold_mm = 50.0;  // eq. 11 radius before the refinement
  // Samples of several nodes at one place, put in one frame through the map's arcs, converge (eq. 11)
  // and anneal as one cloud: two nodes whose layouts both see where the robot stands are one place,
  // not two. Off (--fine-ablate one_place): eq. 11 wants every sample in one node, as printed.
  bool one_place = true;
};

struct FineSeed {
  std::uint16_t node = 0;  // map node index
  Pose2 coarse;            // 2D coarse pose of {R} in {N}
};

struct Particle {
  float x_mm = 0.0f;  // {R} in {N}
  float y_mm = 0.0f;
  float theta_rad = 0.0f;
  float weight = 0.0f;    // normalized over all samples (sum 1)
  std::uint8_t node = 0;  // map node index
};

// One iteration of the filter, for figures (Fig. 9).
struct ParticleSnapshot {
  std::uint16_t iteration = 0;
  std::uint16_t count = 0;
  Particle particles[kMaxParticles];
};

struct FinePoseResult {
  std::uint16_t node = 0;
  Pose2 pose;                    // {R} in {N}: the eq. 12 estimate (kPaper) or its refinement (kDefault)
  std::uint16_t iterations = 0;  // SIR iterations run (initial samples are iteration 0)
  bool converged = false;        // eq. 11 reached before max_iterations
  // In [0, 1]: inlier_fraction * node_weight_share (docs/fine_pose.md).
  float confidence = 0.0f;
  std::uint16_t snapshots_written = 0;
  Pose2 filter_pose;               // the eq. 12 estimate of the filter, before any refinement
  float node_weight_share = 0.0f;  // weight held by the chosen node at the last iteration
  float inlier_fraction = 0.0f;    // robot points within kConfidenceInlierMm of the layout at `pose`
  float spread_mm = 0.0f;          // the samples' eq. 11 spread at the last iteration
};

// Eq. 8: from the overlap counts N of all samples, ω = N / ΣN, G = K / ω_max,
// π = exp(-G (ω_max - ω)) / Σ exp(...). All counts zero gives uniform weights.
// kInvalidArgument for K <= 0 or mismatched sizes, kEmptyInput for no counts.
Status paper_weights(Span<const std::uint32_t> overlap_counts, double K, Span<float> weights_out);

// Holds every scratch buffer of the filter (about 85 KB): keep it in static storage.
class FinePoseEstimator {
 public:
  // `snapshots` may be empty. When it is shorter than the number of iterations,
  // the first ones are kept and the last slot always holds the final iteration.
  // `node_factors`, kDefault only: per map node, a factor on every sample's weight at every iteration
  // (the recognition evidence that tells look-alike layouts apart; object_factors() in post_filter.h).
  // Empty (the default) or all ones: the laser alone. kInvalidArgument for more than kMaxNodes factors
  // or one that is not finite and positive.
  Status estimate(const Map& map, Span<const FineSeed> seeds, Span<const Point2> robot_scan_mm,
                  const FinePoseConfig& config, Span<ParticleSnapshot> snapshots, FinePoseResult* out,
                  Span<const float> node_factors = Span<const float>());

  // The same filter from given initial samples (a second look: the earlier samples moved by the
  // odometry, and new seeds' samples) instead of seeds: their poses and nodes are kept, their weights
  // reset; the number of samples is initial.size() (config.samples is not used). kNoCandidates when
  // empty, kCapacityExceeded beyond kMaxParticles or kMaxFineSeeds nodes, kNonFiniteInput /
  // kOutOfRange for a sample that is not finite or beyond kMaxSeedOffsetMm.
  Status estimate_from(const Map& map, Span<const Particle> initial, Span<const Point2> robot_scan_mm,
                       const FinePoseConfig& config, Span<ParticleSnapshot> snapshots, FinePoseResult* out,
                       Span<const float> node_factors = Span<const float>());

  // Eq. 9 overlap N: occupied cells of `node`'s grid image that contain at least one
  // point of `robot_scan_mm` placed at `pose` ({R} in {N}); each cell counted once.
  Result<std::uint32_t> overlap_count(const Map& map, std::uint16_t node, Span<const Point2> robot_scan_mm,
                                      const Pose2& pose);

 private:
  Status validate(const Map& map, Span<const FineSeed> seeds, Span<const Point2> robot_scan_mm,
                  const FinePoseConfig& config) const;
  Status load_factors(Span<const float> node_factors);
  void prepare_scan(Span<const Point2> robot_scan_mm);
  void initialize(Span<const FineSeed> seeds, const FinePoseConfig& config);
  // The iterations from the samples in place, and the answer (estimate, estimate_from).
  Status run(const Map& map, Span<const FineSeed> seeds, const FinePoseConfig& config,
             Span<ParticleSnapshot> snapshots, FinePoseResult* out);
  void weigh(const FinePoseConfig& config, float kernel_mm);
  void select_and_propose(const FinePoseConfig& config);
  void update_spread();
  bool single_node() const;
  double mean_spread_mm() const;
  void relate_nodes(const Map& map, Span<const FineSeed> seeds);
  double node_spread_mm() const;
  double place_spread_mm() const;
  void record(Span<ParticleSnapshot> snapshots, std::uint16_t iteration, std::uint16_t* written) const;
  std::uint16_t heaviest_node(float* share) const;
  Pose2 weighted_mean(std::uint16_t node, bool around_heaviest) const;
  std::uint32_t overlap(const NodeGridView& v, float x_mm, float y_mm, float theta_rad);
  Pose2 refine(const NodeGridView& v, const Pose2& start, float start_inlier_mm) const;
  // kDefault: refine(v, filter_pose, kernel_mm) when it explains at least as many points, else filter_pose.
  Pose2 refined_if_better(const NodeGridView& v, const Pose2& filter_pose, float kernel_mm) const;

  NodeGridView views_[kMaxNodes];
  Particle particles_[2][kMaxParticles];
  std::uint32_t current_ = 0;  // which of particles_ holds the current set
  std::uint32_t count_ = 0;
  float cumulative_[kMaxParticles];
  float score_[kMaxParticles];
  std::uint32_t overlap_[kMaxParticles];
  // Per node: proposal noise of the annealed kDefault proposal (x, y, θ).
  float spread_[kMaxNodes][3];
  float node_factor_[kMaxNodes];
  // kDefault: each seeded node's frame in the first seed's node frame (through the map's arcs), so
  // that samples of several nodes at one place count as converged (place_spread_mm).
  Pose2 node_in_reference_[kMaxNodes];
  bool related_ = false;               // every seeded node is connected to the first one
  bool factors_active_ = false;        // this estimate() has node factors
  Point2 scan_[kMaxScanPoints];        // robot scan, {R}, mm
  Point2 scan_cells_[kMaxScanPoints];  // the same in grid cells (kPaper overlap)
  std::uint32_t scan_count_ = 0;
  Point2 filter_scan_[kMaxFilterPoints];  // kDefault: evenly strided subsample
  std::uint32_t filter_count_ = 0;
  std::uint32_t stamp_[kMaxScanPoints];  // per occupied cell of a node: generation of the last count
  std::uint32_t generation_ = 0;
  Rng rng_;
};

}  // namespace hybridloc::algo
