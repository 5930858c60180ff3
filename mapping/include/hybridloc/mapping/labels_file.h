// The labels file: what a person (or `hybridloc-sim label-truth`) drew over a recording's views, as
// JSON (docs/recording-format.md, "Labels file"):
//   {"format": "hybridloc-labels", "version": 1, "origin": {"x_mm", "y_mm", "theta_deg"},
//    "nodes": [{"name", "region_mm": [[x, y], ...], "views": [{"view", "objects": [{"label",
//    "polygon_px": [[u, v], ...]}]}]}]}
// The reader refuses by name: unknown format or version, a polygon with fewer than 3 (or more than
// 256) vertices, a region with fewer than 3 (or more than 64), a label empty or longer than 15 bytes, a
// number that is not finite, a missing or mistyped field; apply_labels refuses an unknown node name and
// a view out of range. Host code (nlohmann-json); errors are values, nothing throws out of here.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping {

inline constexpr int kLabelsFormatVersion = 1;
inline constexpr std::size_t kLabelMaxBytes = 15;
inline constexpr std::size_t kLabelPolygonMinVertices = 3;
inline constexpr std::size_t kLabelPolygonMaxVertices = 256;
inline constexpr std::size_t kLabelRegionMinVertices = 3;
inline constexpr std::size_t kLabelRegionMaxVertices = 64;

struct LabelPixel {
  double u_px = 0.0;  // column in the view's rectified left image
  double v_px = 0.0;  // row
};

struct LabelObject {
  std::string label;  // 1-15 bytes
  std::vector<LabelPixel> polygon_px;
};

struct LabelView {
  std::size_t view = 0;  // flattened index among the node's views (as the reader lists them)
  std::vector<LabelObject> objects;
};

struct LabelNode {
  std::string name;
  std::vector<algo::Point2> region_mm;  // empty: none drawn
  std::vector<LabelView> views;
};

struct Labels {
  int version = kLabelsFormatVersion;
  bool has_origin = false;
  algo::Pose2 origin;  // node 0's pose on the floor plan (the map frame); theta in rad here, deg in JSON
  std::vector<LabelNode> nodes;
};

// On failure false, *error names the problem and where ("nodes[2].views[0].objects[1]: polygon_px has 2
// vertices (at least 3)"), *out unchanged.
bool parse_labels(const std::string& json, Labels* out, std::string* error);
// "PATH: cannot open: ..." or "PATH: " + the parse error.
bool load_labels(const std::string& path, Labels* out, std::string* error);
// The JSON text (parses back to the same labels; theta_deg converted from rad).
std::string format_labels(const Labels& labels);
// "PATH: ..." on failure.
bool write_labels(const std::string& path, const Labels& labels, std::string* error);

// Puts the labels on the recording: origin (when given), each node's region (when given), and the
// label of every feature of a labelled view whose pixel lies inside one of its polygons (a feature in
// polygons of two different labels stays unlabelled; a feature without a pixel is not labelled).
// Features of the labelled nodes' views not inside any polygon get no label (earlier labels cleared).
// Refuses (false, *error, *rec unchanged) an unknown node name ("labels: node \"hall\" is not in the
// recording") and a view out of range ("labels: node \"kitchen\": view 9 out of range (6 views)").
bool apply_labels(const Labels& labels, Recording* rec, std::string* error);

}  // namespace hybridloc::mapping
