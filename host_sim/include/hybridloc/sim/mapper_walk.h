// The mapper's walk in the simulator: the robot drives from node point to node point of a world (the
// places the mapper chose, in the order of its `node` records) along a free path, scanning every
// waypoint_step_mm, and records what its sensors give: scans with a drifting odometry pose, and at
// each node point, and at the node's stations where its region reaches beyond the node point's close
// sight, the camera's pan directions. The mapper labels the features of objects in those
// views (here from the simulation's object at each feature, as a human picks model views in the
// paper); clutter stays unlabelled. The mapper also marks where the first node point is on its floor
// plan (the world's frame is the floor plan) and, with draw_regions, outlines each node's area on it
// (the world's node regions). Nothing else of the world's truth enters the recording.
// The walk is a plan (plan_mapping_walk: the poses the robot stands at, in order) and its execution
// (record_mapping), so that `hybridloc-sim walk` (the firmware's service requests) and `hybridloc-sim
// label-truth` follow the very path `hybridloc-sim record` drives.
// Called by build_map (map_builder.h), `hybridloc-sim record`, `walk` and `label-truth`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/status.h"
#include "hybridloc/mapping/recording.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

class RenderedCamera;

struct MapperWalkOptions {
  std::uint64_t seed = 1;
  // Null: the feature-level camera; otherwise the camera from rendered pixels.
  RenderedCamera* rendered = nullptr;
  bool draw_regions = true;
  double waypoint_step_mm = 500.0;  // a scan at least this often along the path
  double clearance_mm = 300.0;      // the robot's radius and a margin, for the path
  double grid_mm = 100.0;           // cell of the path planner's grid
  // Stations: where the node point's camera does not see part of the node's region (beyond its range,
  // or hidden at camera height), the mapper also stands, camera and laser, within this of that part
  // (docs/decisions.md, "Stations"). Negative: half the camera's range; 0: the node point only.
  double station_reach_mm = -1.0;
  // Odometry noise of one step of d mm turning by a rad: sigma_xy = d * trans_per_mm + 2 mm each,
  // sigma_theta = rot_rad + d * rot_per_mm + |a| * rot_per_rad.
  double odometry_trans_per_mm = 0.02;
  double odometry_rot_rad = algo::deg_to_rad(0.3);
  double odometry_rot_per_mm = algo::deg_to_rad(1.0) / 1000.0;
  double odometry_rot_per_rad = 0.02;
};

struct MapperWalkReport {
  std::size_t scans = 0;
  std::size_t stations = 0;  // places stood at besides the node points
  double path_mm = 0.0;      // length driven
  std::string failure;       // when record_mapping fails: which node and why
};

// One place of the walk where the robot stands and scans: a waypoint on the way (a scan), a node point
// or one of a node's stations (a scan and the camera's pan directions).
enum class WalkStepKind : std::uint8_t { kWaypoint, kNodePoint, kStation };

struct WalkStep {
  WalkStepKind kind = WalkStepKind::kWaypoint;
  algo::Pose2 pose;           // the true pose in the world (facing where it drives; a node's heading)
  std::size_t node = 0;       // index into World::nodes: stood at, or (waypoint) walked to
  std::uint32_t station = 0;  // kStation: 1, 2, ... (the node's stations reached, in order); else 0
  // The random stream of the step's scan (and camera): a new stream seeded with `seed` when
  // new_stream, otherwise the previous step's stream goes on (the waypoints of one leg share one).
  std::uint64_t seed = 0;
  bool new_stream = true;
};

struct WalkPlan {
  std::vector<WalkStep> steps;  // in the order walked; the first is the first node point
  std::size_t stations = 0;     // kStation steps
  std::string failure;          // when plan_mapping_walk fails: which node and why
};

// The mapper's walk through sim's world (options: seed, grid, clearance, waypoint step, station
// reach). kNoNodes for a world without nodes, kInvalidArgument when no free path joins two
// consecutive node points (the failure names them). The poses do not depend on the seed.
Status plan_mapping_walk(const Simulator& sim, const MapperWalkOptions& options, WalkPlan* out);

// The step where `node` was stood at for its sweep `station` (0: the node point), or null.
const WalkStep* find_sweep(const WalkPlan& plan, std::size_t node, std::uint32_t station);

// Fills *out (cleared first) by walking plan_mapping_walk's plan. kNoNodes for a world without nodes,
// kInvalidArgument when no free path joins two consecutive node points (the failure names them), or the
// rendered camera's error.
Status record_mapping(const Simulator& sim, const MapperWalkOptions& options, mapping::Recording* out,
                      MapperWalkReport* report = nullptr);

}  // namespace hybridloc::sim
