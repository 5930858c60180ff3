// Experiment 5 (issue 21): tracking after the answer. Random walks through the world's free space
// with the mapper's drifting odometry (MapperWalkOptions' noise model), a scan every step_mm; a
// global localization (the firmware's localize: camera and laser) starts the tracker (tracker.h),
// and at random moments the robot is kidnapped: carried to another free place at least
// kidnap_min_mm away while the odometry reports no motion. The tracker must say `lost`; the next
// global localization starts it again. results.json key `experiment5`. Host code.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/status.h"

namespace hybridloc::sim {

class Simulator;

struct Experiment5Options {
  std::uint64_t seed = 1;
  int walks = 4;                    // each walk_mm long
  double walk_mm = 50000.0;         // 50 m
  double step_mm = 250.0;           // a scan (and a tracker update) at least this often along the path
  double turn_step_rad = 0.5;       // turns on the spot, a scan at least this often
  double kidnap_every_mm = 8000.0;  // mean distance walked between kidnappings
  double kidnap_min_mm = 2000.0;    // a kidnapping carries the robot at least this far
  double clearance_mm = 350.0;      // the robot's radius and a margin, for the free path
  double segment_max_mm = 4000.0;   // one straight leg of the walk at most
  int fresh_trials = 50;  // fresh global localizations at random free places, besides the walks' starts
};

struct Experiment5Result {
  int walks = 0;
  double walked_mm = 0.0;
  int scans = 0;              // tracker updates
  int tracked_scans = 0;      // answered `tracking`, outside the scans right after a kidnapping
  int wrong_scans = 0;        // of those, more than kWrongPlaceMm or kWrongPlaceDeg from the truth
  double p95_error_mm = 0.0;  // over the tracked scans
  double p95_error_deg = 0.0;
  double median_error_mm = 0.0;
  double median_error_deg = 0.0;
  double max_error_mm = 0.0;
  int kidnaps = 0;
  int lost_within_5 = 0;   // kidnappings answered `lost` within 5 scans
  int lost_scans_max = 0;  // the most scans a detected kidnapping took to be `lost`
  int relocalized = 0;     // kidnappings whose first global localization after `lost` was right
  int relocalization_tries = 0;
  int lost_late = 0;         // kidnappings answered `lost` later than 5 scans after
  int false_lost = 0;        // `lost` without a kidnapping
  int fresh_globals = 0;     // global localizations at random free places and at the walks' starts
  int fresh_right = 0;       // of those, localized and right
  int global_wrong = 0;      // global localizations answered localized at a wrong place
  int wrong_start_lost = 0;  // of those, tracked from there and then `lost` (the tracker caught it)
  int wrong_scans_after_wrong_start = 0;  // wrong_scans tracked from such a wrong start
  double track_ms_median = 0.0;           // CPU of one tracker update
  double wrong_place_rate() const {
    return tracked_scans > 0 ? static_cast<double>(wrong_scans) / tracked_scans : 0.0;
  }
  double lost_within_5_rate() const {
    return kidnaps > 0 ? static_cast<double>(lost_within_5) / kidnaps : 0.0;
  }
  double relocalized_rate() const {
    return relocalization_tries > 0 ? static_cast<double>(relocalized) / relocalization_tries : 0.0;
  }
  double fresh_rate() const {
    return fresh_globals > 0 ? static_cast<double>(fresh_right) / fresh_globals : 0.0;
  }
};

// Fills `obs` (scene features and scan) as the camera and the lasers see the robot at `pose` (world).
using ObserveFn = std::function<Status(const algo::Pose2& pose, algo::Rng& rng, algo::Observation* obs)>;

Experiment5Result run_experiment5(const Simulator& sim, const algo::Map& map, algo::Localizer& localizer,
                                  algo::Observation& obs, const algo::LocalizerConfig& config,
                                  const ObserveFn& observe, const Experiment5Options& options);

// The results.json value of key "experiment5".
std::string experiment5_json(const Experiment5Result& r);
// One line for the log and the report.
std::string experiment5_summary(const Experiment5Result& r);

}  // namespace hybridloc::sim
