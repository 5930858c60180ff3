// The experiments' report: report.md, results.json and the SVG figures, from ReportData.
#include "hybridloc/sim/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

#include "hybridloc/algo/ablation.h"
#include "hybridloc/sim/svg.h"

namespace hybridloc::sim {

using algo::Pose2;

namespace {

std::string fmt(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

const char* node_color(int node) {
  static const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return node < 0 ? "#000000" : colors[node % 10];
}

std::string node_name(const World& w, int node) {
  if (node < 0 || static_cast<std::size_t>(node) >= w.nodes.size()) return "-";
  return w.nodes[static_cast<std::size_t>(node)].name;
}

double mean_ms(const std::vector<Trial>& t) {
  double s = 0.0;
  for (const Trial& x : t) s += x.localize_ms;
  return t.empty() ? 0.0 : s / static_cast<double>(t.size());
}

double correct_rate(const std::vector<Trial>& t) {
  int ok = 0;
  for (const Trial& x : t) ok += x.correct() ? 1 : 0;
  return t.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(t.size());
}

// The share of trials answered `a`.
double answer_rate(const std::vector<Trial>& t, algo::PlaceAnswer a) {
  int n = 0;
  for (const Trial& x : t) n += x.answer == a ? 1 : 0;
  return t.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(t.size());
}

// The share of all trials answered `localized` more than 500 mm or 10 deg from the truth.
double wrong_place_rate(const std::vector<Trial>& t) {
  int n = 0;
  for (const Trial& x : t) n += x.wrong_place() ? 1 : 0;
  return t.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(t.size());
}

// The node the samples converged into, before the region hand-over.
double filter_correct_rate(const std::vector<Trial>& t) {
  int ok = 0;
  for (const Trial& x : t) ok += (x.status == Status::kOk && x.filter_node == x.true_node) ? 1 : 0;
  return t.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(t.size());
}

int with_pose(const std::vector<Trial>& t) {
  int n = 0;
  for (const Trial& x : t) n += x.has_pose() ? 1 : 0;
  return n;
}

std::vector<double> times(const std::vector<Trial>& t) {
  std::vector<double> v;
  for (const Trial& x : t) v.push_back(x.localize_ms);
  return v;
}

void draw_world(SvgCanvas& c, const World& w, bool regions, bool labels) {
  if (regions) {
    for (std::size_t n = 0; n < w.nodes.size(); ++n) {
      std::vector<double> xy;
      for (const Vec2& v : w.nodes[n].region.vertices_mm) {
        xy.push_back(v.x_mm);
        xy.push_back(v.y_mm);
      }
      c.polygon(xy.data(), static_cast<int>(xy.size() / 2), node_color(static_cast<int>(n)), "none", 0.0,
                0.08);
    }
  }
  for (const Obstacle& o : w.obstacles) {
    std::vector<double> xy;
    for (const Vec2& v : o.shape.vertices_mm) {
      xy.push_back(v.x_mm);
      xy.push_back(v.y_mm);
    }
    const bool wall = o.height_mm >= 2000.0;
    c.polygon(xy.data(), static_cast<int>(xy.size() / 2), wall ? "#555" : "#c9b79c",
              wall ? "#333" : "#8a7a60", 0.8);
  }
  for (const ObjectSpec& o : w.objects) {
    if (!o.present) continue;
    const double ca = std::cos(o.yaw_rad), sa = std::sin(o.yaw_rad);
    const double hx = o.depth_mm / 2, hy = o.width_mm / 2;
    double xy[8];
    const double corners[4][2] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
    for (int k = 0; k < 4; ++k) {
      xy[2 * k] = o.x_mm + ca * corners[k][0] - sa * corners[k][1];
      xy[2 * k + 1] = o.y_mm + sa * corners[k][0] + ca * corners[k][1];
    }
    c.polygon(xy, 4, "#f2c14e", "#a07800", 1.0);
    if (labels) c.text(o.x_mm, o.y_mm - 30, o.label, 12, "#6b4f00");
  }
  for (std::size_t n = 0; n < w.nodes.size(); ++n) {
    const Pose2& p = w.nodes[n].pose;
    c.circle(p.x_mm, p.y_mm, 5, node_color(static_cast<int>(n)), "#000");
    c.arrow(p.x_mm, p.y_mm, p.theta_rad, 18, node_color(static_cast<int>(n)), 2.0);
    if (labels) c.text(p.x_mm + 120, p.y_mm + 120, w.nodes[n].name, 12, node_color(static_cast<int>(n)));
  }
}

Pose2 particle_world(const World& w, const algo::Particle& p) {
  return algo::compose(w.nodes[p.node].pose, Pose2{p.x_mm, p.y_mm, p.theta_rad});
}

bool save(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path);
  if (f) f << text;
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

std::string candidate_labels(const algo::Map& map, const algo::CandidateReport& c) {
  std::string s;
  for (std::uint16_t o : c.common_objects) {
    if (!s.empty()) s += ", ";
    s += map.object(o).label.text;
  }
  return s;
}

std::string json_error(const PoseError& e) {
  return "{\"x_mm\": " + fmt(e.x_mm, 3) + ", \"y_mm\": " + fmt(e.y_mm, 3) +
         ", \"theta_deg\": " + fmt(e.theta_deg, 4) + "}";
}

std::string json_single(const Trial& t) {
  // A failed localization has no error to report: null, not a zero that looks perfect.
  const bool has_error = t.status == Status::kOk && t.true_node >= 0;
  return "{\"true_node\": " + std::to_string(t.true_node) +
         ", \"estimated_node\": " + std::to_string(t.estimated_node) + ", \"status\": \"" +
         status_message(t.status) +
         "\", \"error\": " + (has_error ? json_error(t.error) : std::string("null")) + "}";
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

// Failures by cause: {"wrong node": 3, ...}.
std::string json_failures(const std::vector<Trial>& t) {
  std::vector<std::string> causes;
  std::vector<int> counts;
  for (const Trial& x : t) {
    const std::string c = failure_cause(x);
    if (c.empty()) continue;
    const auto it = std::find(causes.begin(), causes.end(), c);
    if (it == causes.end()) {
      causes.push_back(c);
      counts.push_back(1);
    } else {
      ++counts[static_cast<std::size_t>(it - causes.begin())];
    }
  }
  std::string j = "{";
  for (std::size_t i = 0; i < causes.size(); ++i)
    j += (i ? ", " : "") + json_string(causes[i]) + ": " + std::to_string(counts[i]);
  return j + "}";
}

std::string json_exp3(const std::vector<Trial>& t) {
  const ErrorStats s = error_stats(t);
  const std::vector<double> ms = times(t);
  // Statistics over no pose at all are null, not zeros that look perfect.
  auto stat = [&](const PoseError& e) { return s.count > 0 ? json_error(e) : std::string("null"); };
  auto rate = [&](double r) { return t.empty() ? std::string("null") : fmt(r, 4); };
  return "{\"positions\": " + std::to_string(t.size()) + ", \"poses\": " + std::to_string(s.count) +
         ", \"correct_node_rate\": " + (t.empty() ? std::string("null") : fmt(correct_rate(t), 4)) +
         ", \"localized_rate\": " + rate(answer_rate(t, algo::PlaceAnswer::kLocalized)) +
         ", \"ambiguous_rate\": " + rate(answer_rate(t, algo::PlaceAnswer::kAmbiguous)) +
         ", \"not_localized_rate\": " + rate(answer_rate(t, algo::PlaceAnswer::kNotLocalized)) +
         ", \"wrong_place_rate\": " + rate(wrong_place_rate(t)) + ", \"failures\": " + json_failures(t) +
         ", \"median_error\": " + stat(s.median) + ", \"mean_error\": " + stat(s.mean) +
         ", \"p95_error\": " + stat(s.p95) +
         ", \"localize_ms\": {\"median\": " + fmt(percentile(ms, 0.5), 3) +
         ", \"p95\": " + fmt(percentile(ms, 0.95), 3) + "}}";
}

// A CSV field in double quotes, its own quotes doubled (labels may hold commas and quotes).
std::string csv_quoted(const std::string& v) {
  std::string q = "\"";
  for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// Every experiment 3 trial of both variants, one line each: what the answer classification and its
// calibration are measured on.
std::string exp3_csv(const ReportData& r) {
  std::ostringstream c;
  c << "variant,truth_x_mm,truth_y_mm,truth_theta_deg,true_node,estimated_node,status,answer,converged,"
       "node_share,inlier_fraction,spread_mm,confidence,world_error_mm,world_error_deg,wrong_place,"
       "look_alike_ratio,reason,recognized,people,removed\n";
  for (int v = 0; v < 2; ++v) {
    const char* name = algo::fine_variant_name(v == 0 ? r.primary : r.other);
    for (const Trial& t : r.exp3[v]) {
      c << name << "," << fmt(t.truth_world.x_mm, 1) << "," << fmt(t.truth_world.y_mm, 1) << ","
        << fmt(algo::rad_to_deg(t.truth_world.theta_rad), 2) << "," << t.true_node << "," << t.estimated_node
        << "," << status_message(t.status) << "," << algo::place_answer_name(t.answer) << ","
        << (t.converged ? 1 : 0) << "," << fmt(t.node_share, 4) << "," << fmt(t.inlier_fraction, 4) << ","
        << fmt(t.spread_mm, 1) << "," << fmt(t.confidence, 4) << ","
        << (t.status == Status::kOk ? fmt(t.world_error_mm(), 1) : std::string()) << ","
        << (t.status == Status::kOk ? fmt(t.world_error_deg(), 2) : std::string()) << ","
        << (t.wrong_place() ? 1 : 0) << "," << fmt(t.look_alike_ratio, 3) << "," << csv_quoted(t.reason)
        << "," << csv_quoted(t.recognized_labels) << "," << t.people << "," << csv_quoted(t.removed_labels)
        << "\n";
    }
  }
  return c.str();
}

std::string json_variant(const ReportData& r, int i) {
  const algo::FineVariant v = i == 0 ? r.primary : r.other;
  return std::string("{\"variant\": \"") + algo::fine_variant_name(v) +
         "\", \"experiment1\": " + json_single(r.exp1[i]) + ", \"experiment2\": " + json_single(r.exp2[i]) +
         ", \"experiment3\": " + json_exp3(r.exp3[i]) + "}";
}

// Figure 8 analog: (a) the robot's scan and recognized objects in {R};
// (b) the chosen node's layout and objects in {N}, with the scan at the estimate.
bool fig8(const ReportData& r, const algo::Map& map, const std::string& path, std::string* error) {
  const double half = 6000.0;
  SvgCanvas c(
      -half, -half, 3 * half + 1000.0, half, 1100,
      "Fig. 8 analog: (a) robot scan and recognized objects in {R}   (b) node layout at the estimate");
  // (a) centred at 0.
  for (const algo::Point2& p : r.exp1_scan) c.circle(p.x_mm, p.y_mm, 1.2, "#333");
  c.arrow(0, 0, 0, 20, "#d62728", 2);
  std::vector<std::string> drawn;  // an object recognized in several nodes is drawn once
  for (const algo::NodeRecognition& nr : r.exp1_recognition.nodes) {
    for (std::uint16_t o : nr.common_objects) {
      const std::string label = map.object(o).label.text;
      if (std::find(drawn.begin(), drawn.end(), label) != drawn.end()) continue;
      drawn.push_back(label);
      double sx = 0, sy = 0;
      int n = 0;
      for (const algo::FeatureMatch& m : nr.matches) {
        if (m.object != o) continue;
        sx += r.exp1_features[m.scene_feature].position_mm.x_mm;
        sy += r.exp1_features[m.scene_feature].position_mm.y_mm;
        ++n;
      }
      if (n == 0) continue;
      c.circle(sx / n, sy / n, 5, "#f2c14e", "#a07800");
      c.text(sx / n, sy / n + 150, map.object(o).label.text, 12, "#6b4f00");
    }
  }
  // (b) centred at 2*half + 1000.
  const double ox = 2 * half + 1000.0;
  const algo::LocalizationResult& lr = r.exp1_result[0];
  if (r.exp1[0].status == Status::kOk) {
    const algo::MapNode& node = map.node(lr.node);
    for (const algo::Point2& p : node.scan_mm) c.circle(ox + p.x_mm, p.y_mm, 1.2, "#1f77b4");
    for (std::uint16_t o : node.objects) {
      const algo::MapObject& mo = map.object(o);
      c.circle(ox + mo.centroid_mm.x_mm, mo.centroid_mm.y_mm, 5, "#f2c14e", "#a07800");
      c.text(ox + mo.centroid_mm.x_mm, mo.centroid_mm.y_mm + 150, mo.label.text, 12, "#6b4f00");
    }
    for (const algo::Point2& p : r.exp1_scan) {
      const algo::Point2 q = algo::transform(lr.pose, p);
      c.circle(ox + q.x_mm, q.y_mm, 1.0, "#d62728", "none", 0.7);
    }
    c.circle(ox, 0, 5, "#1f77b4", "#000");
    c.arrow(ox + lr.pose.x_mm, lr.pose.y_mm, lr.pose.theta_rad, 20, "#d62728", 2);
    c.text_px(c.width_px() - 10, c.height_px() - 10,
              "blue: layout of node " + std::string(node.name.text) + "; red: robot scan at the fine pose",
              11, "#222", "end");
  }
  return c.save(path, error);
}

// Figure 9 analog: samples at the start, the middle and the end of the fine-pose filter.
bool fig9(const ReportData& r, const std::string& path, std::string* error) {
  const World& w = r.world;
  const std::size_t n = r.exp1_snapshots.size();
  if (n == 0) return save(path, "<svg xmlns=\"http://www.w3.org/2000/svg\"/>\n", error);
  const std::size_t picks[3] = {0, n / 2, n - 1};
  std::ostringstream all;
  const double panel_w = 520;
  double panel_h = 0;
  std::string parts[3];
  for (int k = 0; k < 3; ++k) {
    const algo::ParticleSnapshot& s = r.exp1_snapshots[picks[k]];
    SvgCanvas c(0, 0, w.width_mm, w.height_mm, panel_w,
                (k == 0   ? "start"
                 : k == 1 ? "middle"
                          : "end") +
                    std::string(" (iteration ") + std::to_string(s.iteration) + ")");
    draw_world(c, w, true, false);
    for (int i = 0; i < s.count; ++i) {
      const Pose2 p = particle_world(w, s.particles[i]);
      c.circle(p.x_mm, p.y_mm, 2.0, node_color(s.particles[i].node), "none", 0.6);
    }
    c.circle(r.exp1_pose.x_mm, r.exp1_pose.y_mm, 4, "none", "#000");
    panel_h = c.height_px();
    std::string svg = c.str();
    // Strip the outer <svg> tags to nest the panel.
    const std::size_t a = svg.find('>') + 1, b = svg.rfind("</svg>");
    parts[k] = svg.substr(a, b - a);
  }
  all << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 3 * panel_w + 20 << "\" height=\""
      << panel_h + 30 << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int k = 0; k < 3; ++k)
    all << "<g transform=\"translate(" << k * (panel_w + 10) << ",0)\">" << parts[k] << "</g>\n";
  all << "<text x=\"10\" y=\"" << panel_h + 20
      << "\" font-size=\"11\" font-family=\"sans-serif\">Fig. 9 analog: samples coloured by the node they "
         "carry, "
         "drawn in the world; black circle: true position</text>\n</svg>\n";
  return save(path, all.str(), error);
}

// Figure 12 analog: estimates over the map and the error histograms.
bool fig12(const ReportData& r, const std::string& map_path, const std::string& hist_path,
           std::string* error) {
  const World& w = r.world;
  SvgCanvas c(0, 0, w.width_mm, w.height_mm, 1000,
              std::string("Fig. 12 analog: ") + std::to_string(r.exp3[0].size()) + " test positions (" +
                  algo::fine_variant_name(r.primary) + "); red: wrong node or no pose");
  draw_world(c, w, true, true);
  for (const Trial& t : r.exp3[0]) {
    if (t.status != Status::kOk) {
      c.circle(t.truth_world.x_mm, t.truth_world.y_mm, 5, "#d62728");
      continue;
    }
    const Pose2 est =
        algo::compose(w.nodes[static_cast<std::size_t>(t.estimated_node)].pose, t.estimate_in_node);
    const std::string col = t.correct() ? "#2ca02c" : "#d62728";
    c.circle(est.x_mm, est.y_mm, 3, col);
    c.arrow(est.x_mm, est.y_mm, est.theta_rad, 12, col, 1.2);
  }
  if (!c.save(map_path, error)) return false;
  std::ostringstream h;
  const double W = 330, H = 220;
  h << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 3 * W + 40 << "\" height=\"" << 2 * H + 30
    << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int v = 0; v < 2; ++v) {
    std::vector<double> ex, ey, et;
    for (const Trial& t : r.exp3[v]) {
      if (t.status != Status::kOk) continue;
      ex.push_back(std::fabs(t.error.x_mm));
      ey.push_back(std::fabs(t.error.y_mm));
      et.push_back(std::fabs(t.error.theta_deg));
    }
    const std::string name = algo::fine_variant_name(v == 0 ? r.primary : r.other);
    const double xy_hi = name == "paper" ? 100.0 : 40.0, th_hi = name == "paper" ? 5.0 : 1.0;
    h << svg_histogram(ex.data(), static_cast<int>(ex.size()), 0, xy_hi, 20, name + ": |error x|", "mm", 10,
                       v * H, W - 20, H - 10);
    h << svg_histogram(ey.data(), static_cast<int>(ey.size()), 0, xy_hi, 20, name + ": |error y|", "mm",
                       W + 10, v * H, W - 20, H - 10);
    h << svg_histogram(et.data(), static_cast<int>(et.size()), 0, th_hi, 20, name + ": |error θ|", "deg",
                       2 * W + 10, v * H, W - 20, H - 10);
  }
  h << "</svg>\n";
  return save(hist_path, h.str(), error);
}

bool world_figure(const ReportData& r, const std::string& path, std::string* error) {
  const World& w = r.world;
  SvgCanvas c(0, 0, w.width_mm, w.height_mm, 1000,
              "World '" + w.name + "': walls, furniture, objects (yellow), nodes with their regions");
  draw_world(c, w, true, true);
  return c.save(path, error);
}

}  // namespace

std::string summary_line(const ReportData& r) {
  const ErrorStats s = error_stats(r.exp3[0]);
  const std::vector<double> ms = times(r.exp3[0]);
  std::ostringstream o;
  o << "experiment 3 (" << algo::fine_variant_name(r.primary) << ", camera "
    << camera_mode_name(r.options.camera) << ", world " << r.world.name << ", seed " << r.options.seed << ", "
    << r.exp3[0].size() << " positions): correct node " << fmt(100.0 * correct_rate(r.exp3[0]), 1) << " %, ";
  if (s.count == 0) {
    o << "no pose at any position";
  } else {
    o << "median |error| x " << fmt(s.median.x_mm, 1) << " mm, y " << fmt(s.median.y_mm, 1) << " mm, theta "
      << fmt(s.median.theta_deg, 2) << " deg, p95 " << fmt(s.p95.x_mm, 1) << " / " << fmt(s.p95.y_mm, 1)
      << " mm / " << fmt(s.p95.theta_deg, 2) << " deg over " << s.count << " poses";
  }
  o << ", localize median " << fmt(percentile(ms, 0.5), 1) << " ms; failures: " << failure_counts(r.exp3[0]);
  return o.str();
}

bool write_report(const ReportData& r, std::string* error) {
  const std::string dir = r.options.out_dir;
  const World& w = r.world;
  if (r.map == nullptr) {
    *error = "report without a map";
    return false;
  }
  const algo::Map& map = *r.map;
  const std::string vp = algo::fine_variant_name(r.primary), vo = algo::fine_variant_name(r.other);
  std::ostringstream md;
  md << "# hybridloc experiments: world '" << w.name << "', seed " << r.options.seed << "\n\n";
  md << "Generated by `hybridloc-sim experiments`. Fine-pose variants: **" << vp << "** (leads) and " << vo
     << ", run on the same observations. Errors are absolute, in the true node's frame.\n\n";
  md << "Camera: **" << camera_mode_name(r.options.camera) << "**"
     << (r.camera_note.empty() ? std::string() : " (" + r.camera_note + ")") << ". Run time "
     << fmt(r.run_s, 1) << " s.\n\n";
  for (const std::string& a : r.options.ablations) {
    for (std::size_t i = 0; i < algo::ablation_count(); ++i) {
      const algo::AblationInfo info = algo::ablation_at(i);
      if (a == info.name)
        md << "Ablation: **" << a << " off** (`--fine-ablate " << a << "`): " << info.what << ".\n\n";
    }
  }
  md << "![world](world.svg)\n\n## Map\n\n| node | landmark objects (features) | scan points "
        "|\n|---|---|---|\n";
  for (const auto& n : r.map_report.nodes) {
    md << "| " << n.name << " | ";
    for (std::size_t k = 0; k < n.objects.size(); ++k) {
      md << (k ? ", " : "") << n.objects[k];
      if (k < n.object_feature_counts.size()) md << " (" << n.object_feature_counts[k] << ")";
    }
    md << " | " << n.scan_points << " |\n";
  }

  // Experiment 1.
  const Trial& e1 = r.exp1[0];
  md << "\n## Experiment 1: one random location (Table 1 analog)\n\n";
  md << "Robot at world (" << fmt(r.exp1_pose.x_mm, 0) << " mm, " << fmt(r.exp1_pose.y_mm, 0) << " mm, "
     << fmt(algo::rad_to_deg(r.exp1_pose.theta_rad), 1) << "°), in the region of node "
     << node_name(w, e1.true_node) << ". Recognized objects: ";
  for (std::size_t k = 0; k < r.exp1_result[0].recognized.size(); ++k)
    md << (k ? ", " : "") << r.exp1_result[0].recognized[k].text;
  md << ".\n\n| candidate node | common objects | p(z\\|N,m) | kept | X [mm] | Y [mm] | θ [°] | z [mm] | θx "
        "[°] | θy [°] |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const algo::CandidateReport& c : r.exp1_result[0].candidates) {
    md << "| " << map.node(c.node).name.text << " | " << candidate_labels(map, c) << " | "
       << (c.has_vicinity ? fmt(c.vicinity_probability) : std::string("n/a")) << " | "
       << (c.candidate ? "yes" : "no") << " | ";
    if (c.coarse_status == Status::kOk) {
      md << fmt(c.coarse.x_mm) << " | " << fmt(c.coarse.y_mm) << " | "
         << fmt(algo::rad_to_deg(c.coarse.yaw_rad)) << " | " << fmt(c.coarse.z_mm) << " | "
         << fmt(algo::rad_to_deg(c.coarse.roll_rad)) << " | " << fmt(algo::rad_to_deg(c.coarse.pitch_rad))
         << " |\n";
    } else {
      md << status_message(c.coarse_status) << " | | | | | |\n";
    }
  }
  md << "\n| fine pose | node | X [mm] | Y [mm] | θ [°] | iterations | converged | confidence |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (int v = 0; v < 2; ++v) {
    const Trial& t = r.exp1[v];
    if (t.status != Status::kOk) {
      md << "| " << (v == 0 ? vp : vo) << " | no pose: " << failure_cause(t) << " | | | | | | |\n";
      continue;
    }
    md << "| " << (v == 0 ? vp : vo) << " | " << node_name(w, t.estimated_node) << " | "
       << fmt(t.estimate_in_node.x_mm) << " | " << fmt(t.estimate_in_node.y_mm) << " | "
       << fmt(algo::rad_to_deg(t.estimate_in_node.theta_rad)) << " | " << t.iterations << " | "
       << (t.converged ? "yes" : "no") << " | " << fmt(t.confidence) << " |\n";
  }
  md << "| ground truth | " << node_name(w, e1.true_node) << " | " << fmt(e1.truth_in_node.x_mm) << " | "
     << fmt(e1.truth_in_node.y_mm) << " | " << fmt(algo::rad_to_deg(e1.truth_in_node.theta_rad))
     << " | | | |\n";
  for (int v = 0; v < 2; ++v) {
    if (!r.exp1[v].has_pose()) {
      md << "| error (" << (v == 0 ? vp : vo) << ") | | no pose | | | | | |\n";
      continue;
    }
    md << "| error (" << (v == 0 ? vp : vo) << ") | | " << fmt(r.exp1[v].error.x_mm) << " | "
       << fmt(r.exp1[v].error.y_mm) << " | " << fmt(r.exp1[v].error.theta_deg) << " | | | |\n";
  }
  md << "\n![Fig. 8 analog](fig8_scan_objects.svg)\n\n![Fig. 9 analog](fig9_samples.svg)\n";

  // Experiment 2.
  md << "\n## Experiment 2: the same location in a dynamic scene (Table 2 analog)\n\n";
  md << "Three people around the robot at";
  for (const PersonSpec& p : r.exp2_people) md << " (" << fmt(p.x_mm, 0) << ", " << fmt(p.y_mm, 0) << ")";
  md << " mm; objects removed: ";
  for (std::size_t k = 0; k < r.exp2_removed.size(); ++k) md << (k ? ", " : "") << r.exp2_removed[k];
  md << (r.exp2_removed.empty() ? "none" : "") << "; recognized: ";
  if (!r.exp2_single_object)
    md << "(the removals did not reach a single recognized object in 64 observations) ";
  for (std::size_t k = 0; k < r.exp2_result[0].recognized.size(); ++k)
    md << (k ? ", " : "") << r.exp2_result[0].recognized[k].text;
  md << "; candidate nodes: ";
  int nc = 0;
  for (const algo::CandidateReport& c : r.exp2_result[0].candidates)
    if (c.candidate) md << (nc++ ? ", " : "") << map.node(c.node).name.text;
  md << ".\n\n| relative to node " << node_name(w, r.exp2[0].true_node)
     << " | x [mm] | y [mm] | θz [°] | z [mm] | θx [°] | θy [°] |\n|---|---|---|---|---|---|---|\n";
  for (const algo::CandidateReport& c : r.exp2_result[0].candidates) {
    if (static_cast<int>(c.node) != r.exp2[0].true_node || c.coarse_status != Status::kOk) continue;
    md << "| coarse pose | " << fmt(c.coarse.x_mm) << " | " << fmt(c.coarse.y_mm) << " | "
       << fmt(algo::rad_to_deg(c.coarse.yaw_rad)) << " | " << fmt(c.coarse.z_mm) << " | "
       << fmt(algo::rad_to_deg(c.coarse.roll_rad)) << " | " << fmt(algo::rad_to_deg(c.coarse.pitch_rad))
       << " |\n";
  }
  for (int v = 0; v < 2; ++v) {
    const Trial& t = r.exp2[v];
    if (t.status != Status::kOk) {
      md << "| fine pose (" << (v == 0 ? vp : vo) << ") | no pose: " << failure_cause(t) << " | | | | | |\n";
      continue;
    }
    md << "| fine pose (" << (v == 0 ? vp : vo) << ", node " << node_name(w, t.estimated_node) << ") | "
       << fmt(t.estimate_in_node.x_mm) << " | " << fmt(t.estimate_in_node.y_mm) << " | "
       << fmt(algo::rad_to_deg(t.estimate_in_node.theta_rad)) << " | | | |\n";
  }
  md << "| ground truth | " << fmt(r.exp2[0].truth_in_node.x_mm) << " | " << fmt(r.exp2[0].truth_in_node.y_mm)
     << " | " << fmt(algo::rad_to_deg(r.exp2[0].truth_in_node.theta_rad)) << " | | | |\n";
  for (int v = 0; v < 2; ++v) {
    if (!r.exp2[v].has_pose()) {
      md << "| error (" << (v == 0 ? vp : vo) << ") | no pose | | | | | |\n";
      continue;
    }
    md << "| error (" << (v == 0 ? vp : vo) << ") | " << fmt(r.exp2[v].error.x_mm) << " | "
       << fmt(r.exp2[v].error.y_mm) << " | " << fmt(r.exp2[v].error.theta_deg) << " | | | |\n";
  }

  // Experiment 3.
  md << "\n## Experiment 3: " << r.exp3[0].size() << " random free positions\n\n";
  md << "Scenes: " << r.exp3_people << " people in all (0-4 a scene, 0.7-3 m from the robot) and "
     << r.exp3_removed << " objects removed in all (0-30 % a scene), drawn from the seed; the map was built "
     << "without them" << (r.options.scene_changes ? "" : " (off: `--static-scenes`)") << ".\n\n";
  md << "| variant | correct node | samples' node (before hand-over) | poses | median \\|e\\| x / y [mm], θ "
        "[°] | "
        "mean | 95th percentile | localize ms median / p95 |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (int v = 0; v < 2; ++v) {
    const ErrorStats s = error_stats(r.exp3[v]);
    const std::vector<double> ms = times(r.exp3[v]);
    md << "| " << (v == 0 ? vp : vo) << " | " << fmt(100.0 * correct_rate(r.exp3[v]), 1) << " % | "
       << fmt(100.0 * filter_correct_rate(r.exp3[v]), 1) << " % | " << with_pose(r.exp3[v]) << " / "
       << r.exp3[v].size() << " | ";
    if (s.count == 0) {
      md << "no pose | no pose | no pose | " << fmt(percentile(ms, 0.5), 1) << " / "
         << fmt(percentile(ms, 0.95), 1) << " |\n";
      continue;
    }
    md << fmt(s.median.x_mm, 1) << " / " << fmt(s.median.y_mm, 1) << ", " << fmt(s.median.theta_deg, 2)
       << " | " << fmt(s.mean.x_mm, 1) << " / " << fmt(s.mean.y_mm, 1) << ", " << fmt(s.mean.theta_deg, 2)
       << " | " << fmt(s.p95.x_mm, 1) << " / " << fmt(s.p95.y_mm, 1) << ", " << fmt(s.p95.theta_deg, 2)
       << " | " << fmt(percentile(ms, 0.5), 1) << " / " << fmt(percentile(ms, 0.95), 1) << " |\n";
  }
  md << "| the paper (real robot) | - | - | 150 | 30.72 / 32.48, 3.71 | 39.1 / 40.21, 4.05 | - | - |\n";
  md << "\nWhat the firmware would answer (algo/place_answer.h; wrong place: `localized` more than "
     << kWrongPlaceMm << " mm or " << kWrongPlaceDeg << " deg from the truth in the world):\n\n"
     << "| variant | localized | ambiguous | not localized | wrong place |\n|---|---|---|---|---|\n";
  for (int v = 0; v < 2; ++v) {
    md << "| " << (v == 0 ? vp : vo) << " | "
       << fmt(100.0 * answer_rate(r.exp3[v], algo::PlaceAnswer::kLocalized), 1) << " % | "
       << fmt(100.0 * answer_rate(r.exp3[v], algo::PlaceAnswer::kAmbiguous), 1) << " % | "
       << fmt(100.0 * answer_rate(r.exp3[v], algo::PlaceAnswer::kNotLocalized), 1) << " % | "
       << fmt(100.0 * wrong_place_rate(r.exp3[v]), 1) << " % |\n";
  }
  md << "\nError statistics cover the positions with a pose (\"poses\"); the others are failures, listed "
        "below. "
        "The default variant hands a pose over to the node whose area holds it (docs/decisions.md); the "
        "third "
        "column is the node its samples converged into before that.\n";
  md << "\n(localize ms: the whole `Localizer::localize` call from features and scan, this machine, one "
        "thread; mean "
     << fmt(mean_ms(r.exp3[0]), 1) << " ms for " << vp << ".)\n";
  for (int v = 0; v < 2; ++v) {
    md << "\nFailures (" << (v == 0 ? vp : vo) << "): ";
    int nf = 0;
    std::ostringstream rows;
    for (std::size_t i = 0; i < r.exp3[v].size(); ++i) {
      const Trial& t = r.exp3[v][i];
      if (t.correct()) continue;
      ++nf;
      rows << "| " << i << " | " << fmt(t.truth_world.x_mm, 0) << ", " << fmt(t.truth_world.y_mm, 0) << ", "
           << fmt(algo::rad_to_deg(t.truth_world.theta_rad), 1) << " | " << node_name(w, t.true_node) << " | "
           << node_name(w, t.estimated_node) << " | " << failure_cause(t) << " | " << t.recognized << " | "
           << t.candidates << " | ";
      if (t.has_pose()) {
        rows << fmt(t.error.x_mm, 0) << ", " << fmt(t.error.y_mm, 0) << ", " << fmt(t.error.theta_deg, 1)
             << " |\n";
      } else {
        rows << "no pose |\n";
      }
    }
    if (nf == 0) {
      md << "none.\n";
    } else {
      md << nf << " (" << failure_counts(r.exp3[v])
         << ").\n\n| # | truth (world x, y mm, θ °) | true node | estimated node | cause | recognized | "
            "candidates | "
            "error x, y mm, θ ° |\n|---|---|---|---|---|---|---|---|\n"
         << rows.str();
    }
  }
  md << "\n![Fig. 12 analog: estimates](fig12_estimates.svg)\n\n![Fig. 12 analog: "
        "errors](fig12_errors.svg)\n";

  md << experiment4_markdown(r.exp4, vp);
  md << "\n## Experiment 5: tracking after the answer, kidnappings\n\n"
     << experiment5_summary(r.exp5)
     << ". Random walks with the mapper's drifting odometry, a static scene (experiment5.h).\n";
  if (!save(dir + "/report.md", md.str(), error)) return false;
  const std::string json = "{\"variant\": \"" + vp + "\", \"experiment1\": " + json_single(r.exp1[0]) +
                           ", \"experiment2\": " + json_single(r.exp2[0]) +
                           ", \"experiment3\": " + json_exp3(r.exp3[0]) +
                           ", \"experiment4\": " + json_experiment4(summarize_experiment4(r.exp4)) +
                           ", \"experiment5\": " + experiment5_json(r.exp5) +
                           ", \"experiment3_people\": " + std::to_string(r.exp3_people) +
                           ", \"experiment3_objects_removed\": " + std::to_string(r.exp3_removed) +
                           ", \"seed\": " + std::to_string(r.options.seed) + ", \"camera\": \"" +
                           camera_mode_name(r.options.camera) + "\", \"world\": \"" + w.name +
                           "\", \"other_variant\": " + json_variant(r, 1) + "}\n";
  if (!save(dir + "/results.json", json, error)) return false;
  if (!save(dir + "/exp3_trials.csv", exp3_csv(r), error)) return false;
  if (!save(dir + "/exp4_trials.csv", experiment4_csv(r.exp4), error)) return false;
  return world_figure(r, dir + "/world.svg", error) && fig8(r, map, dir + "/fig8_scan_objects.svg", error) &&
         fig9(r, dir + "/fig9_samples.svg", error) &&
         fig12(r, dir + "/fig12_estimates.svg", dir + "/fig12_errors.svg", error);
}

}  // namespace hybridloc::sim
