// Builds the hybrid map the way a mapper would: the robot drives from node point to node point and
// records scans on the way and the camera's pan directions at each node point, with the same noisy
// sensors (feature-level or rendered camera); the mapper labels the objects in those views (here from
// the simulation's object at each feature, as a human picks model views in the paper). The map is
// then built from that recording alone (the mapping layer, hybridloc/mapping/recording_map.h): node poses and
// arcs by scan matching, node regions computed from the node points and their scans, one landmark per
// labelled object seen at a node with more than 10 features. The world's truth is used only to score. Called
// by the experiments and tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/base/status.h"
#include "hybridloc/mapping/recording.h"
#include "hybridloc/mapping/recording_map.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

struct MapBuildReport : mapping::RecordingMapReport {
  double path_mm = 0.0;  // length of the mapper's walk
};

class RenderedCamera;

struct MapBuildOptions {
  std::uint64_t seed = 1;
  int landmark_min_features = 11;
  // Null: the feature-level camera. Otherwise the camera from pixels (rendered_camera.h): model
  // features come from the rendered images at the node point, labelled by the object-id image at
  // each keypoint; an object's strongest algo::kMaxFeaturesPerObject are kept.
  RenderedCamera* rendered = nullptr;
  // The mapper draws the node regions (the world's, mapper_walk.h); false: the builder computes them.
  bool draw_regions = true;
  // MapperWalkOptions::station_reach_mm: negative, half the camera's range; 0, the node points only.
  double station_reach_mm = -1.0;
};

// Clears *map, records the mapper's walk and builds the map from it. recording_out (optional) gets
// the recording.
Status build_map(const Simulator& sim, const MapBuildOptions& options, algo::Map* map,
                 MapBuildReport* report = nullptr, mapping::Recording* recording_out = nullptr);

}  // namespace hybridloc::sim
