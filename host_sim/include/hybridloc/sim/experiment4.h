// Experiment 4 (issue 21): look again. At each of experiment 3's positions (same scene: people,
// removed objects), the robot localizes; while the answer is ambiguous it drives the suggested motion
// (algo::LookAgain::suggest; the straight path checked free in the world) and continues
// (LookAgain::look, with the mapper's drifting odometry), at most kExp4MaxMoves moves. results.json:
// "experiment4". Host code.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/look_again.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/status.h"

namespace hybridloc::sim {

class Simulator;

inline constexpr int kExp4MaxMoves = 2;
// The robot's time, modelled: one sweep as the sim board measures it (eight pan/tilt moves and
// settles, issue 21), then the drive at these speeds (turn to the heading, drive, turn back).
inline constexpr double kExp4SweepMs = 8000.0;
inline constexpr double kExp4DriveMmPerS = 300.0;
inline constexpr double kExp4TurnDegPerS = 45.0;
inline constexpr double kExp4PathClearanceMm = 250.0;  // the world's free path: the robot's radius
inline constexpr double kExp4PathStepMm = 50.0;

struct Exp4Trial {
  algo::Pose2 start;  // world
  algo::Pose2 final_truth;
  algo::Pose2 final_estimate;  // world; meaningful when the final answer names a place
  int final_node = -1;
  int moves = 0;
  // After 0, 1, 2 moves: the answer then (the last one when the trial stopped earlier) is localized
  // and within kWrongPlaceMm / kWrongPlaceDeg of the truth.
  bool right_after[kExp4MaxMoves + 1] = {};
  algo::PlaceAnswer answer[kExp4MaxMoves + 1] = {};
  bool wrong_place = false;  // the final answer is localized, but not at the truth
  std::string stop;          // why it stopped: "localized", "not_localized", "no_free_path", ...
  std::string stop_detail;   // no_free_path: what blocked the motions
  std::string reason;        // the final answer's reason (classify_answer)
  double robot_ms = 0.0;     // modelled (kExp4SweepMs, the drive), plus the CPU time
  double cpu_ms = 0.0;       // process CPU time of the localizer's calls
};

struct Exp4Summary {
  int trials = 0;
  double localized_right_rate_by_moves[kExp4MaxMoves + 1] = {};
  double wrong_place_rate = 0.0;
  double moves_mean = 0.0;
  double robot_ms_median = 0.0;
  double cpu_ms_median = 0.0;
  std::vector<std::pair<std::string, int>> stops;  // why the trials stopped, most frequent first
};

// Observes `scene` at a world pose into the observation the localizer reads.
using Exp4Observe = std::function<Status(const Simulator& scene, const algo::Pose2& at, algo::Rng& rng)>;

class Experiment4 {
 public:
  // `world_sim`: the world as mapped (regions, free space); the observation is `obs`.
  Experiment4(const Simulator& world_sim, const algo::Map& map, algo::Localizer& localizer,
              const algo::Observation& obs, Exp4Observe observe);
  // One trial from `start` in `scene` (observed there already: the first look reads obs as it is).
  Exp4Trial trial(const Simulator& scene, const algo::Pose2& start, const algo::LocalizerConfig& config,
                  std::uint64_t seed);

 private:
  bool path_free(const algo::Pose2& from, const algo::Pose2& motion) const;

  const Simulator& world_;
  const algo::Map& map_;
  algo::Localizer& localizer_;
  const algo::Observation& obs_;
  Exp4Observe observe_;
  std::unique_ptr<algo::LookAgain> look_ = std::make_unique<algo::LookAgain>();
  std::unique_ptr<algo::ParticleSnapshot> final_ = std::make_unique<algo::ParticleSnapshot>();
  std::unique_ptr<algo::LocalizationResult> result_ = std::make_unique<algo::LocalizationResult>();
};

Exp4Summary summarize_experiment4(const std::vector<Exp4Trial>& trials);
std::string json_experiment4(const Exp4Summary& s);
std::string experiment4_csv(const std::vector<Exp4Trial>& trials);  // DIR/exp4_trials.csv, one trial a row
// report.md's section (`variant`: the fine-pose variant's name), and the line the run prints.
std::string experiment4_markdown(const std::vector<Exp4Trial>& trials, const std::string& variant);
std::string experiment4_line(const Exp4Summary& s);

}  // namespace hybridloc::sim
