// A small synthetic hybrid map and observations with known answers, for algo
// tests that must not depend on host_sim (they also run on aarch64 under qemu).
//
// Three rectangular rooms, each with its own node frame: room 0 (5 x 4 m) and
// room 2 (5 x 4 m, the same layout) look alike to the laser; room 1 is 6 x 3 m.
// Each node has four objects of 30 features with random unit descriptors; object
// "C2" of node 2 shares its appearance with "C0" of node 0 (identical descriptors,
// different place), so only geometry tells them apart.
#pragma once

#include <cstdint>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"

namespace hybridloc::test {

struct SyntheticWorld {
  static constexpr int kNodes = 3;
  static constexpr int kObjectsPerNode = 4;
  static constexpr int kFeaturesPerObject = 30;
};

// Fills and finalizes *map. Returns the status of the last map call.
Status build_synthetic_map(algo::Map* map, std::uint64_t seed);

// The robot at `robot_in_node` in node `node`'s room: its scan (σ = 10 mm) and
// the features of that room's objects in {R} (3D noise σ = 5 mm, descriptor
// noise 0.03) plus `clutter` random features.
void make_synthetic_observation(const algo::Map& map, int node, const algo::Pose2& robot_in_node,
                                std::uint64_t seed, int clutter, algo::Observation* obs);

}  // namespace hybridloc::test
