// The labels a careful person would draw over a recording of the mapper's walk (`hybridloc-sim
// label-truth`; the labels file of docs/recording-format.md, mapping/labels_file.h): `origin` the
// world's first node pose, each node's world region, and for each of the recording's views the
// outlines of the objects it shows. The robot's true pose of a view comes from the walk's plan
// (mapper_walk.h: the node point or the k-th station of that node); the object-id image of the view is
// rendered there as the simulated camera took it (the direction nearest the reached pan, sim_direction;
// renderer.h), and each visible part of an object's mask
// is outlined (mask_outline.h) with the object's label. As `hybridloc-sim record` labels: at a station
// only the objects standing in the node's region; clutter never. Host code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/recording.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/mask_outline.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

// One camera view of a recording: whose, which, and the angles the mount reached.
struct TruthView {
  std::size_t node = 0;       // index into World::nodes
  std::size_t view = 0;       // flattened index among the node's views (node point's, then stations')
  std::uint32_t station = 0;  // 0: the node point; k: the node's k-th station
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

// The views a recording of the plan holds: per node in world order, the camera's directions at the node
// point (pan 2 pi k / directions, tilt 0), then at each station.
std::vector<TruthView> plan_views(const World& world, const WalkPlan& plan);

// The views of a recording (an MCAP walk read by mapping::read_mcap_recording, or a text recording of
// `hybridloc-sim record`, whose station views say it by their scan): false with *error when a node
// name is not one of the world's.
bool recording_views(const World& world, const mapping::Recording& rec, std::vector<TruthView>* out,
                     std::string* error);

// The pan direction the simulated camera shows for a view whose mount reached pan_rad: the nearest of
// the world camera's directions (the sim board renders that one, level: firmware/boards/sim_board.cpp).
int sim_direction(const CameraSpec& camera, double pan_rad);

// Where a point in the robot frame (mm, z above the floor) appears in that view's left image; false
// when it is not in front of the camera.
bool project_to_view(const CameraSpec& camera, double pan_rad, double tilt_rad, const algo::Point3& robot_mm,
                     double* u_px, double* v_px);

struct LabelTruthReport {
  std::size_t views = 0;
  std::size_t polygons = 0;
  OutlineStats outlines;
};

// The labels of `views` (of sim's world, walked as `plan`), rendered with `renderer` (the same world).
// False with *error when a view's node point or station is not in the plan.
bool label_truth(const Simulator& sim, const Renderer& renderer, const WalkPlan& plan,
                 const std::vector<TruthView>& views, const OutlineOptions& options, mapping::Labels* out,
                 LabelTruthReport* report, std::string* error);

}  // namespace hybridloc::sim
