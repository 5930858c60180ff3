// The mapper: at every node point, one scan and one 8-direction observation;
// objects seen with enough features become the node's landmarks.
#include "hybridloc/sim/map_builder.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "geometry2d.h"
#include "hybridloc/sim/rendered_camera.h"

namespace hybridloc::sim {
namespace {

// Each node gets its own random stream so that editing one node leaves the
// others' recordings unchanged.
std::uint64_t node_seed(std::uint64_t seed, std::size_t node) {
  return seed ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(node) + 1));
}

// Regions sharing more than this length of boundary (a wall thickness) touch.
constexpr double kMinSharedBoundaryMm = 100.0;

// Why a map step failed, for the user: the record it comes from and the limit it hit.
Status failed(MapBuildReport* report, Status s, const std::string& what) {
  if (report != nullptr) report->failure = what + ": " + status_message(s);
  return s;
}

std::string limit(const char* name, std::size_t value) {
  return std::string(" (the localizer holds at most ") + std::to_string(value) + ", algo::" + name + ")";
}

}  // namespace

Status build_map(const Simulator& sim, const MapBuildOptions& options, algo::Map* map,
                 MapBuildReport* report) {
  if (map == nullptr) return Status::kInvalidArgument;
  map->clear();
  if (report != nullptr) report->nodes.clear();
  if (report != nullptr) report->failure.clear();
  const World& w = sim.world();
  if (w.nodes.empty()) return failed(report, Status::kNoNodes, "the world has no 'node' record");
  if (w.nodes.size() > algo::kMaxNodes) {
    return failed(report, Status::kCapacityExceeded,
                  std::to_string(w.nodes.size()) + " nodes" + limit("kMaxNodes", algo::kMaxNodes));
  }

  for (std::size_t n = 0; n < w.nodes.size(); ++n) {
    const NodeSpec& node = w.nodes[n];
    algo::Rng rng(node_seed(options.seed, n));
    const std::vector<algo::Point2> scan = sim.scan(node.pose, rng);
    std::vector<FeatureTruth> truth;
    std::vector<algo::Feature> features;
    if (options.rendered != nullptr) {
      HL_TRY(options.rendered->observe_features(node.pose, rng.next_u64(), &features, &truth));
    } else {
      features = sim.observe_features(node.pose, rng, &truth);
    }

    std::uint16_t node_index = 0;
    const std::string where = "node '" + node.name + "'";
    const Status added =
        map->add_node(node.name.c_str(), Span<const algo::Point2>(scan.data(), scan.size()), &node_index);
    if (added == Status::kEmptyInput) {
      return failed(report, added, where + ": its scan has no points (no laser, or no wall within range)");
    }
    if (added != Status::kOk) {
      return failed(report, added,
                    where + ": scan of " + std::to_string(scan.size()) + " points" +
                        limit("kMaxScanPoints", algo::kMaxScanPoints));
    }
    // The mapper's drawing of the area this node stands for, in the node frame.
    std::vector<algo::Point2> region;
    const algo::Pose2 world_in_node = algo::inverse(node.pose);
    for (const Vec2& v : node.region.vertices_mm) {
      region.push_back(algo::transform(world_in_node,
                                       algo::Point2{static_cast<float>(v.x_mm), static_cast<float>(v.y_mm)}));
    }
    const Status region_set =
        map->set_node_region(node_index, Span<const algo::Point2>(region.data(), region.size()));
    if (region_set != Status::kOk) {
      return failed(report, region_set,
                    where + ": region of " + std::to_string(region.size()) + " vertices" +
                        limit("kMaxRegionVertices", algo::kMaxRegionVertices));
    }
    const Status pose_set = map->set_node_pose(node_index, node.pose);
    if (pose_set != Status::kOk) return failed(report, pose_set, where + ": node pose");

    // Group object features by truth object. A surface feature seen in two
    // adjacent directions enters the model once (its first measurement), as a
    // mapper keeps one model view of each part of an object.
    std::map<int, std::vector<algo::Feature>> by_object;
    std::set<std::pair<int, int>> taken;  // (object, feature on the object)
    std::map<int, std::vector<float>> strength;
    for (std::size_t i = 0; i < features.size(); ++i) {
      const FeatureTruth& t = truth[i];
      if (t.object < 0) continue;  // clutter is part of no model
      if (t.feature >= 0 && !taken.insert({t.object, t.feature}).second) continue;
      by_object[t.object].push_back(features[i]);
      strength[t.object].push_back(t.strength);
    }
    // A model holds at most kMaxFeaturesPerObject: the strongest keypoints (rendered camera).
    for (auto& [object, feats] : by_object) {
      if (feats.size() <= algo::kMaxFeaturesPerObject) continue;
      const std::vector<float>& st = strength[object];
      std::vector<std::size_t> order(feats.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return st[a] > st[b]; });
      std::vector<algo::Feature> kept;
      for (std::size_t k = 0; k < algo::kMaxFeaturesPerObject; ++k) kept.push_back(feats[order[k]]);
      feats = kept;
    }

    MapBuildReport::NodeEntry entry;
    entry.name = node.name;
    entry.scan_points = scan.size();
    for (const auto& [object, feats] : by_object) {
      if (static_cast<int>(feats.size()) < options.landmark_min_features) continue;
      const std::string& label = w.objects[static_cast<std::size_t>(object)].label;
      const Status object_added =
          map->add_object(node_index, label.c_str(), Span<const algo::Feature>(feats.data(), feats.size()));
      if (object_added != Status::kOk) {
        return failed(report, object_added,
                      where + ": landmark '" + label + "' (" + std::to_string(feats.size()) + " features, " +
                          std::to_string(entry.objects.size() + 1) + " landmarks at this node, " +
                          std::to_string(map->object_count() + 1) + " in the map, " +
                          std::to_string(map->features().size() + feats.size()) +
                          " features in the map); the localizer holds at most " +
                          std::to_string(algo::kMaxObjectsPerNode) + " landmarks a node, " +
                          std::to_string(algo::kMaxObjects) + " in the map and " +
                          std::to_string(algo::kMaxMapFeatures) +
                          " map features (algo::kMaxObjectsPerNode, kMaxObjects, kMaxMapFeatures)");
      }
      entry.objects.push_back(label);
      entry.object_feature_counts.push_back(static_cast<int>(feats.size()));
    }
    if (report != nullptr) report->nodes.push_back(entry);
  }

  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    for (std::size_t j = i + 1; j < w.nodes.size(); ++j) {
      const bool consecutive = j == i + 1;
      if (!consecutive &&
          !detail::polygons_touch(w.nodes[i].region, w.nodes[j].region, kMinSharedBoundaryMm)) {
        continue;
      }
      const algo::Pose2 j_in_i = algo::compose(algo::inverse(w.nodes[i].pose), w.nodes[j].pose);
      const Status edge = map->add_edge(static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(j), j_in_i);
      if (edge != Status::kOk) {
        return failed(report, edge,
                      "arc between nodes '" + w.nodes[i].name + "' and '" + w.nodes[j].name + "'" +
                          limit("kMaxEdges", algo::kMaxEdges) +
                          "; arcs join consecutive nodes and touching regions");
      }
    }
  }
  const Status finalized = map->finalize();
  if (finalized != Status::kOk) {
    return failed(report, finalized,
                  "grid images of the node layouts" + limit("kGridPoolCells", algo::kGridPoolCells) +
                      " cells of " + std::to_string(static_cast<int>(algo::kGridCellMm)) +
                      " mm; a layout wider than about 18 m takes a larger share");
  }
  return Status::kOk;
}

}  // namespace hybridloc::sim
