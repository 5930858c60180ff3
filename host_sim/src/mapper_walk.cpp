// plan_mapping_walk and record_mapping (mapper_walk.h): plan a free path between consecutive node points
// on a grid with a scan every waypoint_step_mm, the camera at each node point and at the node's stations
// (the places its region needs besides the node point to be seen from close by); then drive the plan
// with a noisy odometry.
#include "hybridloc/sim/mapper_walk.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include "hybridloc/sim/rendered_camera.h"

namespace hybridloc::sim {

// What the walk records: the mapping layer's recording.
using mapping::RecordedFeature;
using mapping::RecordedNode;
using mapping::RecordedScan;
using mapping::RecordedView;
using mapping::Recording;

namespace {

// Each node gets its own random stream so that editing one node leaves the others' recordings
// unchanged (the same stream as the map builder always used for a node's scan and camera).
std::uint64_t node_seed(std::uint64_t seed, std::size_t node) {
  return seed ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(node) + 1));
}

struct Grid {
  int w = 0, h = 0;
  double cell_mm = 100.0;
  std::vector<char> free;
  int index(int x, int y) const { return y * w + x; }
  bool cell_of(const Vec2& p, int* x, int* y) const {
    *x = static_cast<int>(std::floor(p.x_mm / cell_mm));
    *y = static_cast<int>(std::floor(p.y_mm / cell_mm));
    return *x >= 0 && *y >= 0 && *x < w && *y < h;
  }
  Vec2 centre(int x, int y) const { return Vec2{(x + 0.5) * cell_mm, (y + 0.5) * cell_mm}; }
};

Grid free_grid(const Simulator& sim, double cell_mm, double clearance_mm) {
  Grid g;
  g.cell_mm = cell_mm;
  g.w = std::max(1, static_cast<int>(std::ceil(sim.world().width_mm / cell_mm)));
  g.h = std::max(1, static_cast<int>(std::ceil(sim.world().height_mm / cell_mm)));
  g.free.assign(static_cast<std::size_t>(g.w) * static_cast<std::size_t>(g.h), 0);
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) g.free[g.index(x, y)] = sim.is_free(g.centre(x, y), clearance_mm) ? 1 : 0;
  }
  return g;
}

// Breadth-first 8-connected path of cell centres from a to b (both made passable); empty when none.
std::vector<Vec2> plan_path(Grid g, const Vec2& a, const Vec2& b) {
  int ax, ay, bx, by;
  if (!g.cell_of(a, &ax, &ay) || !g.cell_of(b, &bx, &by)) return {};
  g.free[g.index(ax, ay)] = 1;
  g.free[g.index(bx, by)] = 1;
  std::vector<int> from(g.free.size(), -1);
  std::deque<int> queue;
  const int start = g.index(ax, ay), goal = g.index(bx, by);
  from[start] = start;
  queue.push_back(start);
  while (!queue.empty() && from[goal] < 0) {
    const int c = queue.front();
    queue.pop_front();
    const int cx = c % g.w, cy = c / g.w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= g.w || ny >= g.h) continue;
        const int n = g.index(nx, ny);
        if (!g.free[n] || from[n] >= 0) continue;
        // A diagonal step needs both side cells free (no corner cutting).
        if (dx != 0 && dy != 0 && (!g.free[g.index(cx + dx, cy)] || !g.free[g.index(cx, cy + dy)])) continue;
        from[n] = c;
        queue.push_back(n);
      }
    }
  }
  if (from[goal] < 0) return {};
  std::vector<Vec2> path;
  for (int c = goal; c != start; c = from[c]) path.push_back(g.centre(c % g.w, c / g.w));
  std::reverse(path.begin(), path.end());
  if (!path.empty()) path.pop_back();  // the goal cell's centre: the node point itself follows
  return path;
}

// Points along the path (exclusive of its ends) at most step_mm apart.
std::vector<Vec2> waypoints(const Vec2& a, const std::vector<Vec2>& path, const Vec2& b, double step_mm) {
  std::vector<Vec2> pts;
  pts.push_back(a);
  for (const Vec2& p : path) pts.push_back(p);
  pts.push_back(b);
  std::vector<Vec2> out;
  double run = 0.0;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    run += std::hypot(pts[i].x_mm - pts[i - 1].x_mm, pts[i].y_mm - pts[i - 1].y_mm);
    if (run >= step_mm) {
      out.push_back(pts[i]);
      run = 0.0;
    }
  }
  return out;
}

// The node's stations: where the mapper stands besides the node point, so that the camera sees the
// whole of the node's region from close by. A free place of the region (planner grid, every
// kStationTargetCells cells) needs a station when it is farther than the camera's range from the node
// point, or hidden from it at camera height (walls, tall furniture). Greedy cover: the place (every
// kStationCandidateCells cells) that has the most needing places within half the camera's range and in
// sight, while it brings at least kMinStationGain of the region's places, at most kMaxStationsPerNode.
// A station's view of a needing place within the camera's range settles it.
constexpr int kStationCandidateCells = 3;
constexpr int kStationTargetCells = 2;
constexpr double kMinStationGain = 0.03;
constexpr std::size_t kMaxStationsPerNode = 6;

std::vector<Vec2> stations_of(const Simulator& sim, const Grid& g, const NodeSpec& node, double reach_mm) {
  std::vector<Vec2> out;
  const CameraSpec& cam = sim.world().camera;
  if (reach_mm <= 0.0 || node.region.vertices_mm.size() < 3) return out;
  std::vector<Vec2> targets, candidates;
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      if (!g.free[g.index(x, y)] || !node.region.contains(g.centre(x, y))) continue;
      if (x % kStationTargetCells == 0 && y % kStationTargetCells == 0) targets.push_back(g.centre(x, y));
      if (x % kStationCandidateCells == 0 && y % kStationCandidateCells == 0)
        candidates.push_back(g.centre(x, y));
    }
  }
  if (targets.empty()) return out;
  auto sees = [&](const Vec2& from, const Vec2& t, double within_mm) {
    const double dx = t.x_mm - from.x_mm, dy = t.y_mm - from.y_mm;
    return dx * dx + dy * dy <= within_mm * within_mm && sim.in_sight(from, t, cam.height_mm);
  };
  std::vector<char> settled(targets.size(), 0);
  const Vec2 point{node.pose.x_mm, node.pose.y_mm};
  for (std::size_t t = 0; t < targets.size(); ++t)
    settled[t] = sees(point, targets[t], cam.max_range_mm) ? 1 : 0;
  const std::size_t min_gain =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(kMinStationGain * targets.size())));
  while (out.size() < kMaxStationsPerNode) {
    std::size_t best_gain = 0, best = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      std::size_t gain = 0;
      for (std::size_t t = 0; t < targets.size(); ++t)
        gain += !settled[t] && sees(candidates[c], targets[t], reach_mm) ? 1 : 0;
      if (gain > best_gain) {
        best_gain = gain;
        best = c;
      }
    }
    if (best_gain < min_gain) break;
    out.push_back(candidates[best]);
    for (std::size_t t = 0; t < targets.size(); ++t)
      settled[t] = settled[t] || sees(candidates[best], targets[t], cam.max_range_mm);
  }
  return out;
}

// The plan being made: where the robot is, the heading of the last leg driven, the steps so far.
struct Planner {
  const Simulator& sim;
  const MapperWalkOptions& options;
  Grid grid;
  WalkPlan* plan;
  Vec2 at;
  double arrival_heading = 0.0;

  // Drive from where the robot is to b along a planned free path, a scan on the way (facing where it
  // drives) from one stream of way_seed; false when no free path joins them.
  bool drive_to(const Vec2& b, std::size_t node, std::uint64_t way_seed) {
    const std::vector<Vec2> path = plan_path(grid, at, b);
    if (path.empty() && std::hypot(at.x_mm - b.x_mm, at.y_mm - b.y_mm) > 2.0 * options.grid_mm) return false;
    Vec2 from = at;
    bool first = true;
    for (const Vec2& p : waypoints(at, path, b, options.waypoint_step_mm)) {
      const double heading = std::atan2(p.y_mm - from.y_mm, p.x_mm - from.x_mm);
      WalkStep step;
      step.kind = WalkStepKind::kWaypoint;
      step.pose = algo::Pose2{p.x_mm, p.y_mm, heading};
      step.node = node;
      step.seed = way_seed;
      step.new_stream = first;
      plan->steps.push_back(step);
      first = false;
      from = p;
    }
    if (std::hypot(b.x_mm - from.x_mm, b.y_mm - from.y_mm) > 1.0)
      arrival_heading = std::atan2(b.y_mm - from.y_mm, b.x_mm - from.x_mm);
    at = b;
    return true;
  }

  void stand(WalkStepKind kind, const algo::Pose2& pose, std::size_t node, std::uint32_t station,
             std::uint64_t seed) {
    WalkStep step;
    step.kind = kind;
    step.pose = pose;
    step.node = node;
    step.station = station;
    step.seed = seed;
    plan->steps.push_back(step);
  }
};

// One node: drive to its point (unless it is the first), stand there at the node heading (the node
// frame is the robot frame there), then at each station facing the way it came (no turn on the spot: a
// large turn is where odometry errs most), each with a stream of its own (the node point's recording
// does not depend on the stations). False when the node point cannot be reached.
bool plan_node(Planner* p, std::size_t n, double reach_mm) {
  const World& w = p->sim.world();
  const NodeSpec& node = w.nodes[n];
  const std::uint64_t seed = node_seed(p->options.seed, n);
  if (n > 0 && !p->drive_to(Vec2{node.pose.x_mm, node.pose.y_mm}, n, seed ^ 0xA5A5A5A5ull)) return false;
  p->stand(WalkStepKind::kNodePoint, node.pose, n, 0, seed);
  p->arrival_heading = node.pose.theta_rad;
  const std::vector<Vec2> stations = stations_of(p->sim, p->grid, node, reach_mm);
  std::uint32_t reached = 0;
  for (std::size_t k = 0; k < stations.size(); ++k) {
    const std::uint64_t station_seed = seed ^ (0xC2B2AE3D27D4EB4Full * (k + 1));
    if (!p->drive_to(stations[k], n, station_seed)) continue;  // not reachable: the mapper skips it
    const algo::Pose2 pose{stations[k].x_mm, stations[k].y_mm, p->arrival_heading};
    p->stand(WalkStepKind::kStation, pose, n, ++reached, station_seed ^ 0x5157A710ull);
    ++p->plan->stations;
  }
  return true;
}

// Walks a plan: scans with a drifting odometry, views and the mapper's labels at node points and stations.
struct Walker {
  const Simulator& sim;
  const MapperWalkOptions& options;
  Recording* out;
  MapperWalkReport* report;
  algo::Rng walk_rng;
  algo::Pose2 truth_prev, odometry;  // odometry starts at zero at the first node point
  bool first = true;

  // One scan at a true pose: the odometry follows the true step with noise.
  void take_scan(const algo::Pose2& truth, algo::Rng& rng) {
    if (!first) {
      const algo::Pose2 step = algo::compose(algo::inverse(truth_prev), truth);
      const double d = std::hypot(step.x_mm, step.y_mm);
      const double s_xy = d * options.odometry_trans_per_mm + 2.0;
      const double s_th = options.odometry_rot_rad + d * options.odometry_rot_per_mm +
                          std::fabs(step.theta_rad) * options.odometry_rot_per_rad;
      const algo::Pose2 noisy{step.x_mm + walk_rng.normal(0.0, s_xy), step.y_mm + walk_rng.normal(0.0, s_xy),
                              algo::wrap_angle_rad(step.theta_rad + walk_rng.normal(0.0, s_th))};
      odometry = algo::compose(odometry, noisy);
      if (report != nullptr) report->path_mm += d;
    }
    first = false;
    truth_prev = truth;
    RecordedScan s;
    s.odometry = odometry;
    s.points_mm = sim.scan(truth, rng);
    out->scans.push_back(std::move(s));
  }

  // The camera's pan directions standing at `pose` (the scan just taken there): views and features of
  // the node, the mapper labelling the features on objects. At a station (own_only) the mapper labels
  // only the objects that stand in the node's region: the station is there to see the node's own far
  // parts, and what it sees through a door belongs to the place behind the door.
  Status take_views(RecordedNode* rn, const NodeSpec& node, const algo::Pose2& pose, bool own_only,
                    algo::Rng& rng) {
    const World& w = sim.world();
    const int directions = std::max(1, w.camera.directions);
    const std::size_t first_view = rn->views.size();
    for (int k = 0; k < directions; ++k) {
      rn->views.push_back(RecordedView{2.0 * algo::kPi * k / directions, 0.0,
                                       own_only ? out->scans.size() - 1 : RecordedView::kAtNodePoint});
    }
    std::vector<FeatureTruth> truth;
    std::vector<algo::Feature> features;
    if (options.rendered != nullptr) {
      HL_TRY(options.rendered->observe_features(pose, rng.next_u64(), &features, &truth));
    } else {
      features = sim.observe_features(pose, rng, &truth);
    }
    for (std::size_t i = 0; i < features.size(); ++i) {
      RecordedFeature f;
      f.feature = features[i];
      f.view = first_view + static_cast<std::size_t>(std::clamp(truth[i].direction, 0, directions - 1));
      f.strength = truth[i].strength;
      // The mapper's label: the object the feature lies on; clutter is part of no model.
      if (truth[i].object >= 0) {
        const ObjectSpec& o = w.objects[static_cast<std::size_t>(truth[i].object)];
        if (!own_only || node.region.contains(Vec2{o.x_mm, o.y_mm})) f.label = o.label;
      }
      rn->features.push_back(std::move(f));
    }
    return Status::kOk;
  }

  // A node point: a new node of the recording, with its region as the mapper drew it.
  Status at_node_point(const NodeSpec& node, const algo::Pose2& pose, algo::Rng& rng) {
    take_scan(pose, rng);
    RecordedNode rn;
    rn.name = node.name;
    rn.scan = out->scans.size() - 1;
    if (options.draw_regions) {
      for (const Vec2& v : node.region.vertices_mm) {
        rn.region_mm.push_back(algo::Point2{static_cast<float>(v.x_mm), static_cast<float>(v.y_mm)});
      }
    }
    out->nodes.push_back(std::move(rn));
    return take_views(&out->nodes.back(), node, pose, false, rng);
  }
};

}  // namespace

Status plan_mapping_walk(const Simulator& sim, const MapperWalkOptions& options, WalkPlan* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = WalkPlan{};
  const World& w = sim.world();
  if (w.nodes.empty()) {
    out->failure = "the world has no 'node' record";
    return Status::kNoNodes;
  }
  Planner p{sim,
            options,
            free_grid(sim, options.grid_mm, options.clearance_mm),
            out,
            Vec2{w.nodes[0].pose.x_mm, w.nodes[0].pose.y_mm},
            w.nodes[0].pose.theta_rad};
  // At most the camera's range: a station settles what it sees within that range.
  const double reach_mm =
      std::min(w.camera.max_range_mm,
               options.station_reach_mm >= 0.0 ? options.station_reach_mm : 0.5 * w.camera.max_range_mm);
  for (std::size_t n = 0; n < w.nodes.size(); ++n) {
    if (plan_node(&p, n, reach_mm)) continue;
    out->failure = "no free path (clearance " + std::to_string(static_cast<int>(options.clearance_mm)) +
                   " mm) to node '" + w.nodes[n].name + "' from where the walk was (node '" +
                   w.nodes[n - 1].name + "' or one of its stations)";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

const WalkStep* find_sweep(const WalkPlan& plan, std::size_t node, std::uint32_t station) {
  for (const WalkStep& s : plan.steps) {
    if (s.kind != WalkStepKind::kWaypoint && s.node == node && s.station == station) return &s;
  }
  return nullptr;
}

Status record_mapping(const Simulator& sim, const MapperWalkOptions& options, Recording* out,
                      MapperWalkReport* report) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = Recording{};
  if (report != nullptr) *report = MapperWalkReport{};
  const World& w = sim.world();
  out->source = w.name;
  out->origin = w.nodes.empty() ? algo::Pose2{} : w.nodes[0].pose;
  WalkPlan plan;
  const Status planned = plan_mapping_walk(sim, options, &plan);
  if (planned != Status::kOk) {
    if (report != nullptr) report->failure = plan.failure;
    return planned;
  }
  Walker walker{sim,           options,       out, report, algo::Rng(options.seed ^ 0x5DEECE66Dull),
                algo::Pose2{}, algo::Pose2{}, true};
  algo::Rng stream;
  for (const WalkStep& step : plan.steps) {
    if (step.new_stream) stream = algo::Rng(step.seed);
    const NodeSpec& node = w.nodes[step.node];
    if (step.kind == WalkStepKind::kWaypoint) {
      walker.take_scan(step.pose, stream);
    } else if (step.kind == WalkStepKind::kNodePoint) {
      HL_TRY(walker.at_node_point(node, step.pose, stream));
    } else {
      walker.take_scan(step.pose, stream);
      HL_TRY(walker.take_views(&out->nodes.back(), node, step.pose, true, stream));
      if (report != nullptr) ++report->stations;
    }
  }
  if (report != nullptr) report->scans = out->scans.size();
  return Status::kOk;
}

}  // namespace hybridloc::sim
