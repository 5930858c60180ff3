// The labels file (labels_file.h): nlohmann-json with exceptions kept inside this file (parse errors
// become messages; the value accessors used are checked first, so nothing else throws).
#include "hybridloc/mapping/labels_file.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

namespace hybridloc::mapping {
namespace {

using Json = nlohmann::json;

constexpr const char* kFormatName = "hybridloc-labels";
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

// A finite number at key (or the element itself when key is null) of object j.
bool get_number(const Json& j, const char* key, const std::string& where, double* out, std::string* error) {
  const Json* v = &j;
  if (key != nullptr) {
    if (!j.is_object() || !j.contains(key)) {
      *error = where + ": " + key + " is missing";
      return false;
    }
    v = &j.at(key);
  }
  const std::string name = key != nullptr ? where + "." + key : where;
  if (!v->is_number()) {
    *error = name + " is not a number";
    return false;
  }
  *out = v->get<double>();
  if (!std::isfinite(*out)) {
    *error = name + " is not finite";
    return false;
  }
  return true;
}

// [[x, y], ...] with min..max vertices.
bool get_points(const Json& j, const std::string& where, std::size_t min, std::size_t max,
                std::vector<std::pair<double, double>>* out, std::string* error) {
  if (!j.is_array()) {
    *error = where + " is not an array of [x, y] pairs";
    return false;
  }
  if (j.size() < min || j.size() > max) {
    *error = where + " has " + std::to_string(j.size()) + " vertices (" + std::to_string(min) + "-" +
             std::to_string(max) + ")";
    return false;
  }
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!j[i].is_array() || j[i].size() != 2) {
      *error = at + " is not an [x, y] pair";
      return false;
    }
    double x = 0.0, y = 0.0;
    if (!get_number(j[i][0], nullptr, at + "[0]", &x, error) ||
        !get_number(j[i][1], nullptr, at + "[1]", &y, error)) {
      return false;
    }
    out->push_back({x, y});
  }
  return true;
}

bool parse_object(const Json& j, const std::string& where, LabelObject* out, std::string* error) {
  if (!j.is_object() || !j.contains("label") || !j.at("label").is_string()) {
    *error = where + ": label is missing or not a string";
    return false;
  }
  out->label = j.at("label").get<std::string>();
  if (out->label.empty() || out->label.size() > kLabelMaxBytes) {
    *error = where + ": label \"" + out->label + "\" is " + std::to_string(out->label.size()) + " bytes (1-" +
             std::to_string(kLabelMaxBytes) + ")";
    return false;
  }
  for (char c : out->label) {
    if (static_cast<unsigned char>(c) <= ' ') {
      *error = where + ": label \"" + out->label + "\" has a space or a control character";
      return false;
    }
  }
  if (!j.contains("polygon_px")) {
    *error = where + ": polygon_px is missing";
    return false;
  }
  std::vector<std::pair<double, double>> pts;
  if (!get_points(j.at("polygon_px"), where + ".polygon_px", kLabelPolygonMinVertices,
                  kLabelPolygonMaxVertices, &pts, error)) {
    return false;
  }
  for (const auto& p : pts) out->polygon_px.push_back(LabelPixel{p.first, p.second});
  return true;
}

bool parse_view(const Json& j, const std::string& where, LabelView* out, std::string* error) {
  double view = 0.0;
  if (!get_number(j, "view", where, &view, error)) return false;
  if (view < 0.0 || view != std::floor(view) || view > 1e9) {
    *error = where + ".view is not a whole number >= 0";
    return false;
  }
  out->view = static_cast<std::size_t>(view);
  if (!j.contains("objects")) return true;
  const Json& objects = j.at("objects");
  if (!objects.is_array()) {
    *error = where + ".objects is not an array";
    return false;
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    LabelObject o;
    if (!parse_object(objects[i], where + ".objects[" + std::to_string(i) + "]", &o, error)) return false;
    out->objects.push_back(std::move(o));
  }
  return true;
}

bool parse_node(const Json& j, const std::string& where, LabelNode* out, std::string* error) {
  if (!j.is_object() || !j.contains("name") || !j.at("name").is_string()) {
    *error = where + ": name is missing or not a string";
    return false;
  }
  out->name = j.at("name").get<std::string>();
  if (j.contains("region_mm")) {
    std::vector<std::pair<double, double>> pts;
    if (!get_points(j.at("region_mm"), where + ".region_mm", kLabelRegionMinVertices, kLabelRegionMaxVertices,
                    &pts, error)) {
      return false;
    }
    for (const auto& p : pts)
      out->region_mm.push_back(algo::Point2{static_cast<float>(p.first), static_cast<float>(p.second)});
  }
  if (!j.contains("views")) return true;
  const Json& views = j.at("views");
  if (!views.is_array()) {
    *error = where + ".views is not an array";
    return false;
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    LabelView v;
    if (!parse_view(views[i], where + ".views[" + std::to_string(i) + "]", &v, error)) return false;
    out->views.push_back(std::move(v));
  }
  return true;
}

bool parse_document(const Json& j, Labels* out, std::string* error) {
  if (!j.is_object()) {
    *error = "the labels file is not a JSON object";
    return false;
  }
  if (!j.contains("format") || !j.at("format").is_string() ||
      j.at("format").get<std::string>() != kFormatName) {
    *error = std::string("unknown format (wants \"format\": \"") + kFormatName + "\")";
    return false;
  }
  if (!j.contains("version") || !j.at("version").is_number_integer() ||
      j.at("version").get<long long>() != kLabelsFormatVersion) {
    *error = "unknown version " + (j.contains("version") ? j.at("version").dump() : std::string("(none)")) +
             " (this reader reads version " + std::to_string(kLabelsFormatVersion) + ")";
    return false;
  }
  if (j.contains("origin")) {
    const Json& o = j.at("origin");
    double theta_deg = 0.0;
    if (!get_number(o, "x_mm", "origin", &out->origin.x_mm, error) ||
        !get_number(o, "y_mm", "origin", &out->origin.y_mm, error) ||
        !get_number(o, "theta_deg", "origin", &theta_deg, error)) {
      return false;
    }
    out->origin.theta_rad = theta_deg * kRadPerDeg;
    out->has_origin = true;
  }
  if (!j.contains("nodes") || !j.at("nodes").is_array()) {
    *error = "nodes is missing or not an array";
    return false;
  }
  std::set<std::string> names;
  const Json& nodes = j.at("nodes");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    LabelNode n;
    if (!parse_node(nodes[i], "nodes[" + std::to_string(i) + "]", &n, error)) return false;
    if (!names.insert(n.name).second) {
      *error = "nodes[" + std::to_string(i) + "]: node \"" + n.name + "\" is listed twice";
      return false;
    }
    out->nodes.push_back(std::move(n));
  }
  return true;
}

// Even-odd rule; a point on an edge counts as inside when the crossing test says so.
bool inside(const std::vector<LabelPixel>& poly, double u, double v) {
  bool in = false;
  for (std::size_t i = 0, k = poly.size() - 1; i < poly.size(); k = i++) {
    const LabelPixel& a = poly[i];
    const LabelPixel& b = poly[k];
    if ((a.v_px > v) != (b.v_px > v) && u < (b.u_px - a.u_px) * (v - a.v_px) / (b.v_px - a.v_px) + a.u_px)
      in = !in;
  }
  return in;
}

Json points_json(const std::vector<std::pair<double, double>>& pts) {
  Json a = Json::array();
  for (const auto& p : pts) a.push_back(Json::array({p.first, p.second}));
  return a;
}

}  // namespace

bool parse_labels(const std::string& json, Labels* out, std::string* error) {
  std::string why;
  Labels labels;
  const Json j = Json::parse(json, nullptr, false);
  if (j.is_discarded()) {
    why = "not JSON";
    try {
      const Json again = Json::parse(json);  // throws, with the position
      why = std::string("not JSON (") + again.type_name() + ")";
    } catch (const Json::out_of_range& e) {
      why = std::string("a number is not finite: ") + e.what();  // 1e999: number overflow
    } catch (const Json::exception& e) {
      why = std::string("not JSON: ") + e.what();
    }
  } else if (parse_document(j, &labels, &why)) {
    *out = std::move(labels);
    return true;
  }
  if (error != nullptr) *error = why;
  return false;
}

bool load_labels(const std::string& path, Labels* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error != nullptr) *error = path + ": cannot open";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string why;
  if (!parse_labels(text.str(), out, &why)) {
    if (error != nullptr) *error = path + ": " + why;
    return false;
  }
  return true;
}

std::string format_labels(const Labels& labels) {
  Json j;
  j["format"] = kFormatName;
  j["version"] = labels.version;
  if (labels.has_origin) {
    j["origin"] = {{"x_mm", labels.origin.x_mm},
                   {"y_mm", labels.origin.y_mm},
                   {"theta_deg", labels.origin.theta_rad / kRadPerDeg}};
  }
  j["nodes"] = Json::array();
  for (const LabelNode& n : labels.nodes) {
    Json node;
    node["name"] = n.name;
    if (!n.region_mm.empty()) {
      std::vector<std::pair<double, double>> pts;
      for (const algo::Point2& p : n.region_mm) pts.push_back({p.x_mm, p.y_mm});
      node["region_mm"] = points_json(pts);
    }
    node["views"] = Json::array();
    for (const LabelView& v : n.views) {
      Json view;
      view["view"] = v.view;
      view["objects"] = Json::array();
      for (const LabelObject& o : v.objects) {
        std::vector<std::pair<double, double>> pts;
        for (const LabelPixel& p : o.polygon_px) pts.push_back({p.u_px, p.v_px});
        view["objects"].push_back({{"label", o.label}, {"polygon_px", points_json(pts)}});
      }
      node["views"].push_back(view);
    }
    j["nodes"].push_back(node);
  }
  return j.dump(1) + "\n";
}

bool write_labels(const std::string& path, const Labels& labels, std::string* error) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << format_labels(labels);
  out.close();
  if (!out) {
    if (error != nullptr) *error = path + ": cannot write";
    return false;
  }
  return true;
}

bool apply_labels(const Labels& labels, Recording* rec, std::string* error) {
  // Check everything first: *rec stays unchanged on a refusal.
  std::vector<std::size_t> node_index;
  for (const LabelNode& n : labels.nodes) {
    std::size_t k = 0;
    while (k < rec->nodes.size() && rec->nodes[k].name != n.name) ++k;
    if (k == rec->nodes.size()) {
      if (error != nullptr) *error = "labels: node \"" + n.name + "\" is not in the recording";
      return false;
    }
    for (const LabelView& v : n.views) {
      if (v.view >= rec->nodes[k].views.size()) {
        if (error != nullptr) {
          *error = "labels: node \"" + n.name + "\": view " + std::to_string(v.view) + " out of range (" +
                   std::to_string(rec->nodes[k].views.size()) + " views)";
        }
        return false;
      }
    }
    node_index.push_back(k);
  }
  if (labels.has_origin) rec->origin = labels.origin;
  for (std::size_t i = 0; i < labels.nodes.size(); ++i) {
    const LabelNode& n = labels.nodes[i];
    RecordedNode& node = rec->nodes[node_index[i]];
    if (!n.region_mm.empty()) node.region_mm = n.region_mm;
    for (RecordedFeature& f : node.features) {
      std::string label;
      bool labelled_view = false, conflict = false;
      for (const LabelView& v : n.views) {
        if (v.view != f.view) continue;
        labelled_view = true;
        if (f.u_px < 0.0f || f.v_px < 0.0f) continue;
        for (const LabelObject& o : v.objects) {
          if (!inside(o.polygon_px, f.u_px, f.v_px)) continue;
          if (!label.empty() && label != o.label) conflict = true;
          label = o.label;
        }
      }
      if (labelled_view) f.label = conflict ? std::string() : label;
    }
  }
  return true;
}

}  // namespace hybridloc::mapping
