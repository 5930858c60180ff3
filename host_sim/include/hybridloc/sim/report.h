// Report of the experiments: report.md, results.json and the SVG figures.
#pragma once

#include <string>
#include <vector>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/sim/experiment4.h"
#include "hybridloc/sim/experiment5.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Index 0: the primary variant (options.variant), index 1: the other one.
struct ReportData {
  ExperimentOptions options;
  World world;
  MapBuildReport map_report;
  const algo::Map* map = nullptr;  // the map the experiments ran on
  algo::FineVariant primary = algo::FineVariant::kDefault;
  algo::FineVariant other = algo::FineVariant::kPaper;

  algo::Pose2 exp1_pose;
  std::uint64_t exp1_obs_seed = 0;
  std::vector<algo::Point2> exp1_scan;
  std::vector<algo::Feature> exp1_features;
  algo::RecognitionResult exp1_recognition;
  Trial exp1[2];
  algo::LocalizationResult exp1_result[2];
  std::vector<algo::ParticleSnapshot> exp1_snapshots;

  std::vector<PersonSpec> exp2_people;
  int exp3_people = 0;   // people standing in experiment 3's scenes, summed over the positions
  int exp3_removed = 0;  // objects removed from them, summed
  std::vector<std::string> exp2_removed;
  std::string exp2_kept;
  std::uint64_t exp2_obs_seed = 0;
  bool exp2_single_object = false;  // the removals reached exactly one recognized object
  std::vector<algo::Point2> exp2_scan;
  Trial exp2[2];
  algo::LocalizationResult exp2_result[2];

  std::vector<Trial> exp3[2];
  Experiment5Result exp5;   // tracking (experiment5.h)
  std::string camera_note;  // how the camera ran (rendered: images, time per stage)
  double run_s = 0.0;       // wall time of the whole run up to the report

  // Experiment 4 (experiment4.h): the primary variant, at experiment 3's positions.
  std::vector<Exp4Trial> exp4;
};

bool write_report(const ReportData& r, std::string* error);
std::string summary_line(const ReportData& r);

}  // namespace hybridloc::sim
