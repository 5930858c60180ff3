// Builds the hybrid map the way a mapper would: the robot stands at each node
// point and records a scan and the 8 camera directions with the same noisy
// sensors (feature-level or rendered camera); the mapper labels the objects
// (here from the simulation's truth or the object-id image, as a human picks
// model views in the paper). An object seen from a node with more than 10
// features becomes one of that node's landmarks. Called by the experiments and
// tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/base/status.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

struct MapBuildReport {
  struct NodeEntry {
    std::string name;
    std::vector<std::string> objects;  // labels of the node's landmarks
    std::vector<int> object_feature_counts;
    std::size_t scan_points = 0;
  };
  std::vector<NodeEntry> nodes;
  // When build_map fails: which node, object or arc, and the localizer's limit it hit.
  std::string failure;
};

class RenderedCamera;

struct MapBuildOptions {
  std::uint64_t seed = 1;
  int landmark_min_features = 11;
  // Null: the feature-level camera. Otherwise the camera from pixels (rendered_camera.h): model
  // features come from the rendered images at the node point, labelled by the object-id image at
  // each keypoint; an object's strongest algo::kMaxFeaturesPerObject are kept.
  RenderedCamera* rendered = nullptr;
};

// Clears *map, fills and finalizes it. Edges: consecutive nodes and every pair
// whose regions touch get an arc with their relative pose.
Status build_map(const Simulator& sim, const MapBuildOptions& options, algo::Map* map,
                 MapBuildReport* report = nullptr);

}  // namespace hybridloc::sim
