// `hybridloc-map draw --svg OUT`: the map in its map frame with host_sim's SvgCanvas:
// every node's region, its scan placed by the node pose, the node poses as arrows with
// their names, the arcs, and the object centroids with their labels. Called by map_tool.cpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/sim/svg.h"
#include "map_tool.h"

namespace hybridloc::tools {
namespace {

const char* const kNodeColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                    "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};

const char* colour(std::size_t node) {
  return kNodeColours[node % (sizeof kNodeColours / sizeof kNodeColours[0])];
}

}  // namespace

int draw_command(const LoadedMap& m, const std::string& svg_path, std::FILE* out, std::FILE* err) {
  const algo::Map& map = *m.map;
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](const algo::Point2& p) {
    x0 = std::min(x0, static_cast<double>(p.x_mm));
    y0 = std::min(y0, static_cast<double>(p.y_mm));
    x1 = std::max(x1, static_cast<double>(p.x_mm));
    y1 = std::max(y1, static_cast<double>(p.y_mm));
  };
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    grow(algo::transform(node.pose_in_map, algo::Point2{}));
    for (const algo::Point2& p : node.scan_mm) grow(algo::transform(node.pose_in_map, p));
    for (const algo::Point2& p : node.region_mm) grow(algo::transform(node.pose_in_map, p));
  }
  const double margin_mm = 300.0;
  sim::SvgCanvas svg(x0 - margin_mm, y0 - margin_mm, x1 + margin_mm, y1 + margin_mm, 1000.0,
                     "map: " + std::to_string(map.node_count()) + " nodes, " +
                         std::to_string(map.object_count()) + " objects, " +
                         std::to_string(map.features().size()) + " features");
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    if (node.region_mm.size() < 3) continue;
    std::vector<double> xy;
    for (const algo::Point2& p : node.region_mm) {
      const algo::Point2 q = algo::transform(node.pose_in_map, p);
      xy.push_back(q.x_mm);
      xy.push_back(q.y_mm);
    }
    svg.polygon(xy.data(), static_cast<int>(node.region_mm.size()), colour(n), colour(n), 1.0, 0.08);
  }
  for (const algo::MapEdge& e : map.edges()) {
    const algo::Pose2& a = map.node(e.from).pose_in_map;
    const algo::Pose2 b = algo::compose(a, e.to_in_from);  // the arc's own estimate of `to`
    svg.line(a.x_mm, a.y_mm, b.x_mm, b.y_mm, "#999", 1.5);
  }
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    for (const algo::Point2& p : node.scan_mm) {
      const algo::Point2 q = algo::transform(node.pose_in_map, p);
      svg.circle(q.x_mm, q.y_mm, 1.2, colour(n));
    }
  }
  for (std::size_t o = 0; o < map.object_count(); ++o) {
    const algo::MapObject& obj = map.object(o);
    const algo::Pose2& pose = map.node(obj.node).pose_in_map;
    const algo::Point2 c = algo::transform(pose, algo::Point2{obj.centroid_mm.x_mm, obj.centroid_mm.y_mm});
    svg.circle(c.x_mm, c.y_mm, 4.0, "#fff", colour(obj.node));
    svg.text(c.x_mm, c.y_mm + 120.0, obj.label.text, 10.0, colour(obj.node));
  }
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::Pose2& p = map.node(n).pose_in_map;
    svg.circle(p.x_mm, p.y_mm, 5.0, colour(n), "#000");
    svg.arrow(p.x_mm, p.y_mm, p.theta_rad, 25.0, "#000", 2.0);
    svg.text(p.x_mm, p.y_mm - 250.0, map.node(n).name.text, 12.0, "#000");
  }
  std::string error;
  if (!svg.save(svg_path, &error)) {
    std::fprintf(err, "hybridloc-map draw: %s\n", error.c_str());
    return kMapFileError;
  }
  std::fprintf(out, "wrote %s\n", svg_path.c_str());
  return kMapOk;
}

}  // namespace hybridloc::tools
