// Field-by-field comparison of two maps (names, poses, scans, regions, objects,
// features, edges), bit-exact for floats. Used by the map image round-trip tests in
// tests/algo/test_map_image.cpp and tests/host_sim/test_map_image_home.cpp.
#pragma once

#include <cstring>

#include "hybridloc/algo/map_model.h"

namespace hybridloc::test {

// "" when equal, otherwise the first difference (a static string).
inline const char* map_difference(const algo::Map& a, const algo::Map& b) {
  auto same_bits = [](const void* x, const void* y, std::size_t n) { return std::memcmp(x, y, n) == 0; };
  if (a.node_count() != b.node_count()) return "node count";
  if (a.object_count() != b.object_count()) return "object count";
  if (a.features().size() != b.features().size()) return "feature count";
  if (a.edges().size() != b.edges().size()) return "edge count";
  for (std::size_t i = 0; i < a.node_count(); ++i) {
    const algo::MapNode& p = a.node(i);
    const algo::MapNode& q = b.node(i);
    if (p.name != q.name) return "node name";
    if (!same_bits(&p.pose_in_map, &q.pose_in_map, sizeof p.pose_in_map)) return "node pose";
    if (p.scan_mm.size() != q.scan_mm.size() ||
        !same_bits(p.scan_mm.data(), q.scan_mm.data(), p.scan_mm.size() * sizeof(algo::Point2))) {
      return "node scan";
    }
    if (p.region_mm.size() != q.region_mm.size() ||
        !same_bits(p.region_mm.data(), q.region_mm.data(), p.region_mm.size() * sizeof(algo::Point2))) {
      return "node region";
    }
    if (p.objects.size() != q.objects.size() ||
        !same_bits(p.objects.data(), q.objects.data(), p.objects.size() * sizeof(std::uint16_t))) {
      return "node object list";
    }
  }
  for (std::size_t i = 0; i < a.object_count(); ++i) {
    const algo::MapObject& p = a.object(i);
    const algo::MapObject& q = b.object(i);
    if (p.label != q.label || p.node != q.node || p.first_feature != q.first_feature ||
        p.feature_count != q.feature_count ||
        !same_bits(&p.centroid_mm, &q.centroid_mm, sizeof p.centroid_mm)) {
      return "object";
    }
  }
  for (std::size_t i = 0; i < a.features().size(); ++i) {
    if (!same_bits(&a.features()[i], &b.features()[i], sizeof(algo::Feature))) return "feature";
  }
  for (std::size_t i = 0; i < a.edges().size(); ++i) {
    const algo::MapEdge& p = a.edges()[i];
    const algo::MapEdge& q = b.edges()[i];
    if (p.from != q.from || p.to != q.to || !same_bits(&p.to_in_from, &q.to_in_from, sizeof p.to_in_from)) {
      return "edge";
    }
  }
  if (a.finalized() != b.finalized()) return "finalized";
  for (std::size_t i = 0; a.finalized() && i < a.node_count(); ++i) {
    if (a.grids().view(i).occupied_count != b.grids().view(i).occupied_count) return "grids";
  }
  return "";
}

}  // namespace hybridloc::test
