// Node regions computed from the map's own data: node points (in the map frame, from scan matching)
// and the recorded scans. The free space is what some scan saw free (the inside of its scan polygon).
// Each free place goes to the node reachable from it by the widest free path (the path whose
// narrowest point has the widest clearance, clearances above kRegionOpenClearanceMm counting as
// equal), the shortest such path breaking ties: a doorway is narrower than the rooms it joins, so
// the places behind it go to the node on their side, and an open space holding two node points is
// shared between them by distance. A node's region is the star-shaped polygon of its own places
// around its node point: kRegionRays rays out to its last own place before another node's.
// docs/decisions.md, "Maps from the mapper's recordings".
// Private to the mapping layer; used by recording_map.cpp.
#pragma once

#include <cstddef>
#include <vector>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping::detail {

struct NodeRegions {
  std::vector<std::vector<algo::Point2>> region_mm;  // per node, node frame; >= 3 vertices
  // shared_mm[i][j]: length of free boundary between the places of nodes i and j.
  std::vector<std::vector<double>> shared_mm;
};

inline constexpr double kRegionCellMm = 50.0;
inline constexpr std::size_t kRegionRays = 64;
inline constexpr double kRegionMinRadiusMm = 100.0;
inline constexpr double kRegionOpenClearanceMm = 600.0;

struct PlacedScan {
  algo::Pose2 pose_in_map;
  const std::vector<algo::Point2>* points_mm = nullptr;  // robot frame
};

// node_in_map[i]: node i's frame in the map frame; scans: every recorded scan, placed.
NodeRegions compute_node_regions(const std::vector<algo::Pose2>& node_in_map,
                                 const std::vector<PlacedScan>& scans);

}  // namespace hybridloc::mapping::detail
