// The paper's three experiments in the simulated home (§IV): the main job of
// `hybridloc-sim experiments`. Host code.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/status.h"
#include "hybridloc/sim/stats.h"  // percentile

namespace hybridloc::sim {

// Where scene features and map models come from.
enum class CameraMode : std::uint8_t {
  kFeatures,  // the feature-level camera (camera_sim.cpp): features drawn from the world's lists
  kRendered,  // the camera from pixels (rendered_camera.h): rendered images, SIFT, stereo depth
};
const char* camera_mode_name(CameraMode m);

struct ExperimentOptions {
  std::string world_path;                     // empty: the built-in home
  CameraMode camera = CameraMode::kRendered;  // the main job's; kFeatures is the fast, idealized camera
  std::string textures_dir;     // rendered camera: empty = the world's `textures` record or the default
  std::string eigenspace_path;  // rendered camera: empty = the repository's data/pca_sift/eigenspace.bin
  std::uint64_t seed = 1;
  int positions = 150;
  algo::FineVariant variant = algo::FineVariant::kDefault;  // the variant results.json leads with
  // --fine-ablate NAME (repeatable): the default variant's changes switched off (algo/ablation.h).
  std::vector<std::string> ablations;
  bool scene_changes = true;  // experiment 3: people and removed objects (off: --static-scenes)
  bool stations = true;       // the mapper's stations (mapper_walk.h; off: --no-stations)
  std::string out_dir;
};

// Signed error of an estimate, expressed in the true node's frame.
struct PoseError {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_deg = 0.0;
};

// One localization at one place with one fine-pose variant.
struct Trial {
  algo::Pose2 truth_world;
  int true_node = -1;
  algo::Pose2 truth_in_node;  // truth in the true node's frame
  Status status = Status::kOk;
  int estimated_node = -1;
  int filter_node = -1;          // where the samples converged, before any region hand-over
  algo::Pose2 estimate_in_node;  // in the estimated node's frame
  PoseError error;               // estimate minus truth, in the true node's frame
  bool converged = false;
  int iterations = 0;
  float confidence = 0.0f;
  float node_share = 0.0f;  // the localizer's result (localizer.h)
  float inlier_fraction = 0.0f;
  float spread_mm = 0.0f;
  float look_alike_ratio = 0.0f;  // LocalizationResult::look_alike_ratio
  const char* reason = "";        // classify_answer()'s reason for the answer
  double localize_ms = 0.0;
  int recognized = 0;
  std::string recognized_labels;  // the labels recognized, space-separated
  std::string removed_labels;     // experiment 3: the labels of the objects taken out of the scene
  int people = 0;                 // experiment 3: people in the scene
  int candidates = 0;
  bool observation_overflow = false;  // the scene did not fit the localizer's Observation: not localized
  algo::PlaceAnswer answer = algo::PlaceAnswer::kNotLocalized;  // what the firmware would answer
  algo::Pose2 estimate_world;                                   // the estimate put in the world
  // The answer names the true node (localized or ambiguous; a not_localized answer names no place).
  bool correct() const {
    return status == Status::kOk && answer != algo::PlaceAnswer::kNotLocalized && estimated_node == true_node;
  }
  // Distance and |angle| from the estimate to the truth, in the world (meaningful when status is ok).
  double world_error_mm() const;
  double world_error_deg() const;
  // Answered `localized`, but more than kWrongPlaceMm or kWrongPlaceDeg from the truth in the world.
  bool wrong_place() const;
  // A pose to measure: the answer names a place (not not_localized) and the truth is in a node region.
  bool has_pose() const {
    return status == Status::kOk && answer != algo::PlaceAnswer::kNotLocalized && true_node >= 0;
  }
};

inline constexpr double kWrongPlaceMm = 500.0;
inline constexpr double kWrongPlaceDeg = 10.0;

// Why a trial is not a success, in words ("wrong node", "no candidate node (...)", ...); empty
// when it is one.
std::string failure_cause(const Trial& t);
// Failures counted by cause, most frequent first: "3 wrong node, 1 did not converge"; "none".
std::string failure_counts(const std::vector<Trial>& trials);

struct ErrorStats {
  int count = 0;                // trials with a pose; the statistics mean nothing when it is 0
  PoseError median, mean, p95;  // of absolute errors
};

// Median / mean / 95th percentile of |error| over the trials that returned a pose at a
// place with a true node (the others are failures, counted apart).
ErrorStats error_stats(const std::vector<Trial>& trials);

class Simulator;
// Draws up to kFreePoseDraws uniform positions until one is free (clearance_mm from every
// obstacle and person) and inside some node's region; uniform heading (the test positions of
// experiment 3). False with the reason in *error when no draw was free: there is no fallback.
inline constexpr int kFreePoseDraws = 100000;
bool random_free_pose(const Simulator& sim, algo::Rng& rng, algo::Pose2* out, std::string* error,
                      double clearance_mm = 350.0);

// Runs everything, writes DIR/report.md, DIR/results.json and the SVG figures,
// and prints progress to `log`; the last line printed is the experiment 3 summary.
// Returns false with *error set when the world, the map, a free-pose draw or the output
// fails, and when no position of experiment 3 got a pose (the report is written first).
bool run_experiments(const ExperimentOptions& options, std::ostream& log, std::string* error);

}  // namespace hybridloc::sim
