// build_map_from_recording (recording_map.h).
#include "hybridloc/mapping/recording_map.h"

#include <algorithm>
#include <map>
#include <utility>

#include "drawn_regions.h"
#include "hybridloc/base/utf8.h"
#include "node_regions.h"
#include "scan_graph.h"

namespace hybridloc::mapping {
namespace {

// Two features of one label seen in two views of a node are one part of the object when they lie
// this close and look this alike.
constexpr float kSamePartMm = 150.0f;
constexpr float kSamePartDescriptor = 0.8f;

Status failed(RecordingMapReport* report, Status s, const std::string& what) {
  if (report != nullptr) report->failure = what + ": " + status_message(s);
  return s;
}

std::string limit(const char* name, std::size_t value) {
  return std::string(" (the localizer holds at most ") + std::to_string(value) + ", algo::" + name + ")";
}

bool same_part(const RecordedFeature& a, const RecordedFeature& b) {
  if (a.view == b.view) return false;
  const float dx = a.feature.position_mm.x_mm - b.feature.position_mm.x_mm;
  const float dy = a.feature.position_mm.y_mm - b.feature.position_mm.y_mm;
  const float dz = a.feature.position_mm.z_mm - b.feature.position_mm.z_mm;
  if (dx * dx + dy * dy + dz * dz > kSamePartMm * kSamePartMm) return false;
  float d2 = 0.0f;
  for (std::size_t k = 0; k < algo::kDescriptorDim; ++k) {
    const float e = a.feature.descriptor.v[k] - b.feature.descriptor.v[k];
    d2 += e * e;
  }
  return d2 < kSamePartDescriptor * kSamePartDescriptor;
}

}  // namespace

Status build_map_from_recording(const Recording& rec, const RecordingMapOptions& options, algo::Map* map,
                                RecordingMapReport* report) {
  if (map == nullptr) return Status::kInvalidArgument;
  map->clear();
  if (report != nullptr) *report = RecordingMapReport{};
  if (rec.nodes.empty()) return failed(report, Status::kNoNodes, "the recording has no 'node' record");
  if (rec.nodes.size() > algo::kMaxNodes) {
    return failed(report, Status::kCapacityExceeded,
                  std::to_string(rec.nodes.size()) + " nodes" + limit("kMaxNodes", algo::kMaxNodes));
  }
  for (const RecordedNode& node : rec.nodes) {
    if (node.scan >= rec.scans.size()) {
      return failed(report, Status::kOutOfRange,
                    "node '" + node.name + "': its scan is not in the recording");
    }
    for (const RecordedView& v : node.views) {
      if (scan_of(node, v) >= rec.scans.size()) {
        return failed(report, Status::kOutOfRange,
                      "node '" + node.name + "': a view's scan is not in the recording");
      }
    }
    for (const RecordedFeature& f : node.features) {
      if (f.view >= node.views.size()) {
        return failed(report, Status::kOutOfRange,
                      "node '" + node.name + "': a feature's view is not in the recording");
      }
    }
  }

  detail::ScanGraph graph;
  graph.build(rec, options.seed);
  const std::size_t n = rec.nodes.size();
  // Every scan placed from the first node's scan (one search; consecutive scans are always linked).
  const std::vector<algo::Pose2> scan_in_map = graph.poses_from(rec.nodes[0].scan);
  std::vector<algo::Pose2> node_in_map(n);
  std::vector<std::vector<algo::Point2>> scans(n);
  for (std::size_t i = 0; i < n; ++i) {
    node_in_map[i] = algo::compose(rec.origin, scan_in_map[rec.nodes[i].scan]);
    scans[i] = rec.scans[rec.nodes[i].scan].points_mm;
  }
  std::vector<detail::PlacedScan> placed;
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    placed.push_back(detail::PlacedScan{algo::compose(rec.origin, scan_in_map[k]), &rec.scans[k].points_mm});
  }
  const detail::NodeRegions regions = detail::compute_node_regions(node_in_map, placed);
  if (report != nullptr) {
    report->scans = rec.scans.size();
    report->steps_matched = graph.stats().steps_matched;
    report->steps_odometry = graph.stats().steps_odometry;
    report->steps_turned = graph.stats().steps_turned;
    report->steps_blind = graph.stats().steps_blind;
    report->steps_searched = graph.stats().steps_searched;
    report->closures = graph.stats().closures;
  }

  for (std::size_t i = 0; i < n; ++i) {
    const RecordedNode& node = rec.nodes[i];
    const std::string where = "node '" + node.name + "'";
    std::uint16_t index = 0;
    if (!is_utf8(node.name.data(), node.name.size())) {
      return failed(report, Status::kParseError,
                    where + ": its name is not UTF-8 (names reach the JSON answers)");
    }
    const Status added =
        map->add_node(node.name.c_str(), Span<const algo::Point2>(scans[i].data(), scans[i].size()), &index);
    if (added == Status::kEmptyInput) {
      return failed(report, added, where + ": its scan has no points (no laser, or no wall within range)");
    }
    if (added != Status::kOk) {
      return failed(report, added,
                    where + ": scan of " + std::to_string(scans[i].size()) + " points" +
                        limit("kMaxScanPoints", algo::kMaxScanPoints) + " or a name of at most 15 bytes");
    }
    // The mapper's drawing, in this node's frame; else the computed region.
    std::vector<algo::Point2> region = regions.region_mm[i];
    if (!node.region_mm.empty()) {
      region.clear();
      const algo::Pose2 map_in_node = algo::inverse(node_in_map[i]);
      for (const algo::Point2& v : node.region_mm) region.push_back(algo::transform(map_in_node, v));
    }
    const Status region_set =
        map->set_node_region(index, Span<const algo::Point2>(region.data(), region.size()));
    if (region_set != Status::kOk) {
      return failed(
          report, region_set,
          where + (node.region_mm.empty() ? ": computed region" : ": drawn region of ") +
              (node.region_mm.empty() ? std::string() : std::to_string(region.size()) + " vertices") +
              limit("kMaxRegionVertices", algo::kMaxRegionVertices));
    }
    if (report != nullptr) report->computed_regions += node.region_mm.empty() ? 1 : 0;
    const Status pose_set = map->set_node_pose(index, node_in_map[i]);
    if (pose_set != Status::kOk) return failed(report, pose_set, where + ": node pose");

    // Features of views taken at a station, into the node frame by the scans' matched poses.
    std::vector<RecordedFeature> in_node = node.features;
    for (RecordedFeature& f : in_node) {
      const std::size_t at = scan_of(node, node.views[f.view]);
      if (at == node.scan) continue;
      const algo::Pose2 station_in_node =
          algo::compose(algo::inverse(scan_in_map[node.scan]), scan_in_map[at]);
      const algo::Point2 p = algo::transform(
          station_in_node, algo::Point2{f.feature.position_mm.x_mm, f.feature.position_mm.y_mm});
      f.feature.position_mm.x_mm = p.x_mm;
      f.feature.position_mm.y_mm = p.y_mm;
    }
    // One model per label; the first view's measurement of a part seen in two views.
    std::map<std::string, std::vector<const RecordedFeature*>> by_label;
    std::vector<std::string> order;  // labels in the order first seen
    for (const RecordedFeature& f : in_node) {
      if (f.label.empty()) continue;
      auto& list = by_label[f.label];
      if (list.empty()) order.push_back(f.label);
      bool dup = false;
      for (const RecordedFeature* g : list) dup = dup || same_part(*g, f);
      if (dup) {
        if (report != nullptr) ++report->duplicates_dropped;
        continue;
      }
      list.push_back(&f);
    }
    std::sort(order.begin(), order.end());
    RecordingMapReport::NodeEntry entry;
    entry.name = node.name;
    entry.scan_points = scans[i].size();
    for (const std::string& label : order) {
      std::vector<const RecordedFeature*>& list = by_label[label];
      if (static_cast<int>(list.size()) < options.landmark_min_features) continue;
      // At most kMaxFeaturesPerObject: the strongest keypoints.
      std::stable_sort(list.begin(), list.end(), [](const RecordedFeature* a, const RecordedFeature* b) {
        return a->strength > b->strength;
      });
      if (list.size() > algo::kMaxFeaturesPerObject) list.resize(algo::kMaxFeaturesPerObject);
      if (!is_utf8(label.data(), label.size())) {
        return failed(
            report, Status::kParseError,
            where + ": landmark '" + label + "': its label is not UTF-8 (labels reach the JSON answers)");
      }
      std::vector<algo::Feature> feats;
      for (const RecordedFeature* f : list) feats.push_back(f->feature);
      const Status object_added =
          map->add_object(index, label.c_str(), Span<const algo::Feature>(feats.data(), feats.size()));
      if (object_added != Status::kOk) {
        return failed(
            report, object_added,
            where + ": landmark '" + label + "' (" + std::to_string(feats.size()) + " features, " +
                std::to_string(entry.objects.size() + 1) + " landmarks at this node, " +
                std::to_string(map->object_count() + 1) + " in the map, " +
                std::to_string(map->features().size() + feats.size()) +
                " features in the map); the localizer holds at most " +
                std::to_string(algo::kMaxObjectsPerNode) + " landmarks a node, " +
                std::to_string(algo::kMaxObjects) + " in the map and " +
                std::to_string(algo::kMaxMapFeatures) +
                " map features (algo::kMaxObjectsPerNode, kMaxObjects, kMaxMapFeatures), or a label "
                "longer than the localizer's labels");
      }
      entry.objects.push_back(label);
      entry.object_feature_counts.push_back(static_cast<int>(feats.size()));
    }
    if (report != nullptr) report->nodes.push_back(entry);
  }

  for (std::size_t i = 0; i < n; ++i) {
    std::vector<algo::Pose2> from_i;  // every scan in node i's scan frame, searched once when an arc needs it
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool consecutive = j == i + 1;
      if (!consecutive &&
          !detail::drawn_regions_touch(rec.nodes[i].region_mm, rec.nodes[j].region_mm,
                                       options.min_shared_boundary_mm) &&
          regions.shared_mm[i][j] < options.min_shared_boundary_mm) {
        continue;
      }
      if (from_i.empty()) from_i = graph.poses_from(rec.nodes[i].scan);
      const algo::Pose2 j_in_i = from_i[rec.nodes[j].scan];
      const Status edge = map->add_edge(static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(j), j_in_i);
      if (edge != Status::kOk) {
        return failed(report, edge,
                      "arc between nodes '" + rec.nodes[i].name + "' and '" + rec.nodes[j].name + "'" +
                          limit("kMaxEdges", algo::kMaxEdges) +
                          "; arcs join consecutive nodes and places that share a free boundary");
      }
      if (report != nullptr) {
        report->arcs.push_back(RecordingMapReport::ArcEntry{static_cast<std::uint16_t>(i),
                                                            static_cast<std::uint16_t>(j), j_in_i});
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

}  // namespace hybridloc::mapping
