#include "hybridloc/carmen/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hybridloc/carmen/eval_output.h"
#include "hybridloc/carmen/pcl_icp.h"
#include "hybridloc/sim/svg.h"
#include "text_fields.h"

namespace hybridloc::carmen {

namespace {

using Svg = sim::SvgPixelCanvas;

// A statistic for the tables: "no pose" when nothing was measured (NaN), never a zero.
std::string stat_text(int digits, double v) {
  return std::isnan(v) ? std::string("no pose") : detail::strprintf("%.*f", digits, v);
}

constexpr double kDrawRadiusMm = 8000.0;  // points farther than this from the reference are not drawn

const char* method_color(const std::string& name) {
  if (name == "default") return "#1f5fb4";
  if (name == "paper") return "#e08a1e";
  if (name == "default-filter") return "#17a2b8";
  if (name == kPclIcpName) return "#8e44ad";
  return "#444";
}

// One cumulative-distribution panel on a log10 x axis.
void cdf_panel(Svg* svg, double x0, double y0, double w, double h, const std::vector<MethodRun>& runs,
               bool rotation, double lo, double hi, double threshold, const std::string& title,
               const std::string& unit) {
  const double l0 = std::log10(lo), l1 = std::log10(hi);
  auto px = [&](double v) { return x0 + w * (std::log10(std::clamp(v, lo, hi)) - l0) / (l1 - l0); };
  auto py = [&](double f) { return y0 + h * (1.0 - f); };
  svg->rect(x0, y0, w, h, "none", "#999");
  svg->text(x0 + w / 2, y0 - 8, title, 13, "middle");
  for (int e = static_cast<int>(std::ceil(l0)); e <= static_cast<int>(std::floor(l1)); ++e) {
    const double v = std::pow(10.0, e);
    svg->line(px(v), y0, px(v), y0 + h, "#e4e4e4");
    svg->text(px(v), y0 + h + 14, e >= 0 ? detail::strprintf("%.0f", v) : detail::strprintf("%g", v), 10,
              "middle");
  }
  for (int k = 0; k <= 4; ++k) {
    svg->line(x0, py(k / 4.0), x0 + w, py(k / 4.0), "#e4e4e4");
    svg->text(x0 - 4, py(k / 4.0) + 4, detail::strprintf("%.2f", k / 4.0), 10, "end");
  }
  svg->text(x0 + w / 2, y0 + h + 30, unit + " (log scale)", 11, "middle");
  svg->line(px(threshold), y0, px(threshold), y0 + h, "#c0392b", 1.0, "4,3");
  double legend_y = y0 + 16;
  for (const MethodRun& r : runs) {
    if (!r.available) continue;
    std::vector<double> v;
    for (const PairOutcome& o : r.outcomes) {
      if (o.estimated) v.push_back(rotation ? o.rot_err_deg : o.trans_err_mm);
    }
    std::sort(v.begin(), v.end());
    const double n = static_cast<double>(r.outcomes.size());
    std::vector<std::pair<double, double>> pts;
    pts.emplace_back(px(lo), py(0.0));
    for (std::size_t i = 0; i < v.size(); ++i) {
      pts.emplace_back(px(v[i]), py(static_cast<double>(i) / n));
      pts.emplace_back(px(v[i]), py(static_cast<double>(i + 1) / n));
    }
    pts.emplace_back(px(hi), py(static_cast<double>(v.size()) / n));
    svg->polyline(pts, method_color(r.name), 1.8);
    const Stats& st = rotation ? r.summary.rot_deg : r.summary.trans_mm;
    svg->line(x0 + 8, legend_y - 4, x0 + 26, legend_y - 4, method_color(r.name), 2.5);
    svg->text(x0 + 30, legend_y,
              r.name + "  median " + detail::strprintf(rotation ? "%.2f" : "%.1f", st.median), 10);
    legend_y += 14;
  }
}

struct Box {
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  void add(double x, double y) {
    if (std::hypot(x, y) > kDrawRadiusMm) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
};

void draw_points(Svg* svg, const std::vector<algo::Point2>& pts, const algo::Pose2& pose, const Box& b,
                 double ox, double oy, double scale, double panel_h, const std::string& color, double r,
                 double opacity) {
  for (const algo::Point2& p : pts) {
    const algo::Point2 q = algo::transform(pose, p);
    if (q.x_mm < b.x0 || q.x_mm > b.x1 || q.y_mm < b.y0 || q.y_mm > b.y1) continue;  // clipped to the panel
    svg->circle(ox + (q.x_mm - b.x0) * scale, oy + panel_h - (q.y_mm - b.y0) * scale, r, color, opacity);
  }
}

// The sensor at `pose`: a dot and a 400 mm heading tick.
void draw_sensor(Svg* svg, const algo::Pose2& pose, const Box& b, double ox, double oy, double scale,
                 double panel_h, const std::string& color) {
  const double x = ox + (pose.x_mm - b.x0) * scale, y = oy + panel_h - (pose.y_mm - b.y0) * scale;
  const double len = 400.0 * scale;
  svg->circle(x, y, 3.0, color);
  svg->line(x, y, x + len * std::cos(pose.theta_rad), y - len * std::sin(pose.theta_rad), color, 1.5);
}

bool pair_svg(const std::string& path, std::size_t index, const PairCase& c,
              const std::vector<MethodRun>& runs, std::string* error) {
  std::vector<const MethodRun*> shown;
  for (const MethodRun& r : runs) {
    if (r.available && index < r.outcomes.size()) shown.push_back(&r);
  }
  constexpr double kPanel = 380.0, kTop = 48.0, kGap = 16.0, kBottom = 28.0;
  Box b;
  for (const algo::Point2& p : c.reference_mm) b.add(p.x_mm, p.y_mm);
  for (const algo::Point2& p : c.query_mm) {
    const algo::Point2 q = algo::transform(c.pair.truth, p);
    b.add(q.x_mm, q.y_mm);
  }
  b.add(0.0, 0.0);
  const double margin = 300.0;
  b.x0 -= margin;
  b.y0 -= margin;
  b.x1 += margin;
  b.y1 += margin;
  const double scale = kPanel / std::max(b.x1 - b.x0, b.y1 - b.y0);
  const double panel_h = (b.y1 - b.y0) * scale;
  const double width = kGap + static_cast<double>(shown.size()) * (kPanel + kGap);
  Svg svg(width, kTop + panel_h + kBottom);
  svg.text(kGap, 18,
           "pair " + std::to_string(index) + ": reference scan " + std::to_string(c.pair.reference_scan) +
               " (grey), query scan " + std::to_string(c.pair.query_scan) +
               " at the truth (green) and at the estimate",
           12);
  svg.text(kGap, 34,
           "truth (" + detail::strprintf("%.0f", c.pair.truth.x_mm) + ", " +
               detail::strprintf("%.0f", c.pair.truth.y_mm) + ") mm, " +
               detail::strprintf("%.1f", algo::rad_to_deg(c.pair.truth.theta_rad)) + " deg; guess error " +
               detail::strprintf("%.0f", translation_error_mm(c.guess, c.pair.truth)) + " mm, " +
               detail::strprintf("%.1f", rotation_error_deg(c.guess, c.pair.truth)) + " deg",
           11, "start", "#555");
  for (std::size_t m = 0; m < shown.size(); ++m) {
    const MethodRun& r = *shown[m];
    const PairOutcome& o = r.outcomes[index];
    const double ox = kGap + static_cast<double>(m) * (kPanel + kGap);
    svg.rect(ox, kTop, kPanel, panel_h, "none", "#bbb");
    draw_points(&svg, c.reference_mm, algo::Pose2{}, b, ox, kTop, scale, panel_h, "#888", 1.6, 1.0);
    draw_points(&svg, c.query_mm, c.pair.truth, b, ox, kTop, scale, panel_h, "#2a9d3a", 1.4, 0.8);
    draw_sensor(&svg, algo::Pose2{}, b, ox, kTop, scale, panel_h, "#555");
    draw_sensor(&svg, c.pair.truth, b, ox, kTop, scale, panel_h, "#2a9d3a");
    if (o.estimated) {
      draw_points(&svg, c.query_mm, o.estimate, b, ox, kTop, scale, panel_h, method_color(r.name), 1.4, 0.8);
      draw_sensor(&svg, o.estimate, b, ox, kTop, scale, panel_h, method_color(r.name));
    }
    const std::string verdict = o.estimated ? detail::strprintf("%.1f mm, ", o.trans_err_mm) +
                                                  detail::strprintf("%.2f deg", o.rot_err_deg) +
                                                  (o.success ? "" : "  FAIL")
                                            : "no estimate: " + o.error;
    svg.text(ox + 4, kTop + panel_h + 18, r.name + ": " + verdict, 11, "start", method_color(r.name));
  }
  return svg.save(path, error);
}

}  // namespace

std::vector<std::size_t> pairs_to_draw(const std::vector<MethodRun>& runs) {
  std::vector<std::size_t> picks;
  auto add = [&](std::size_t i) {
    if (std::find(picks.begin(), picks.end(), i) == picks.end()) picks.push_back(i);
  };
  auto worst = [](const MethodRun& r) {
    std::size_t w = 0;
    double we = -1.0;
    for (std::size_t i = 0; i < r.outcomes.size(); ++i) {
      const PairOutcome& o = r.outcomes[i];
      const double e = o.estimated ? o.trans_err_mm + 50.0 * o.rot_err_deg : 1e300;  // 1° weighs like 50 mm
      if (e > we) {
        we = e;
        w = i;
      }
    }
    return w;
  };
  if (runs.empty() || runs.back().outcomes.empty()) return picks;
  const MethodRun& primary = runs.back();
  std::size_t median_pair = 0;
  double best = 1e300;
  for (std::size_t i = 0; i < primary.outcomes.size(); ++i) {
    const PairOutcome& o = primary.outcomes[i];
    if (!o.estimated) continue;
    const double d = std::fabs(o.trans_err_mm - primary.summary.trans_mm.median);
    if (d < best) {
      best = d;
      median_pair = i;
    }
  }
  add(median_pair);
  add(worst(primary));
  for (std::size_t m = 0; m + 1 < runs.size(); ++m) {
    if (runs[m].available && !runs[m].outcomes.empty()) add(worst(runs[m]));
  }
  return picks;
}

bool write_report(const std::string& dir, const ReportInput& in, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    *error = "cannot create " + dir + ": " + ec.message();
    return false;
  }
  const std::vector<MethodRun>& runs = *in.runs;
  const std::vector<PairCase>& cases = *in.cases;

  Svg errors(960, 400);
  cdf_panel(&errors, 70, 40, 380, 300, runs, false, 1.0, 10000.0, kSuccessTranslationMm,
            "fraction of pairs with translation error <= x (success < 100 mm)", "translation error mm");
  cdf_panel(&errors, 560, 40, 380, 300, runs, true, 0.01, 100.0, kSuccessRotationDeg,
            "fraction of pairs with rotation error <= x (success < 2 deg)", "rotation error deg");
  if (!errors.save(dir + "/errors.svg", error)) return false;

  const std::vector<std::size_t> drawn = pairs_to_draw(runs);
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    if (!pair_svg(dir + "/pair_" + std::to_string(k) + ".svg", drawn[k], cases[drawn[k]], runs, error))
      return false;
  }

  std::ostringstream md;
  md << "# Fine pose on a CARMEN log, beside " << (in.peer_note.empty() ? "its peers" : in.peer_note)
     << "\n\n";
  md << "Command: `" << in.command << "`\n\n";
  md << "- log `" << in.log_path << "` (" << in.log->scans.size() << " scans), relations `"
     << in.relations_path << "` (" << in.match_result->relations << " relations)\n";
  md << "- time offset " << detail::strprintf("%.3f", in.match.time_offset_s) << " s, tolerance "
     << detail::strprintf("%.4f", in.match.tolerance_s) << " s: " << in.match_result->matched
     << " relations matched, " << in.match_result->same_scan << " with both ends on the same scan (skipped), "
     << in.match_result->pairs.size() << " pairs; " << cases.size() << " evaluated\n";
  md << "- guess = truth + N(0, sigma), sigma = (" << detail::strprintf("%.0f", in.sigma.x_mm) << " mm, "
     << detail::strprintf("%.0f", in.sigma.y_mm) << " mm, " << detail::strprintf("%.1f", in.sigma.theta_deg)
     << " deg), seed " << in.seed << ", the same guesses for every method\n";
  md << "- success: translation error < " << detail::strprintf("%.0f", kSuccessTranslationMm)
     << " mm and rotation error < " << detail::strprintf("%.0f", kSuccessRotationDeg)
     << " deg; ms = CPU time of the alignment call alone on its thread (one core; "
     << "wall time beside it), setup = CPU time of the reference precomputation (map finalize, kd-tree)\n\n";
  md << "| method | pairs | success | trans mm median | mean | p95 | rot deg median | mean | p95 | ms median "
        "| wall ms "
        "median | setup ms median |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodRun& r : runs) {
    if (!r.available) {
      md << "| " << r.name << " | unavailable: " << r.unavailable_reason << " |||||||||||\n";
      continue;
    }
    const Summary& s = r.summary;
    md << "| " << r.name << " | " << s.pairs << " | " << detail::strprintf("%.1f", 100.0 * s.success_rate)
       << " % | " << stat_text(1, s.trans_mm.median) << " | " << stat_text(1, s.trans_mm.mean) << " | "
       << stat_text(1, s.trans_mm.p95) << " | " << stat_text(2, s.rot_deg.median) << " | "
       << stat_text(2, s.rot_deg.mean) << " | " << stat_text(2, s.rot_deg.p95) << " | "
       << stat_text(2, s.ms.median) << " | " << stat_text(2, s.wall_ms.median) << " | "
       << stat_text(2, s.setup_ms.median) << " |\n";
  }
  // Pairs whose relation agrees with the log's own corrected poses within the success bounds.
  std::vector<bool> agrees(cases.size());
  std::size_t disagreeing = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const algo::Pose2 lp = log_relative_pose(in.log->scans, cases[i].pair);
    agrees[i] = translation_error_mm(lp, cases[i].pair.truth) < kSuccessTranslationMm &&
                rotation_error_deg(lp, cases[i].pair.truth) < kSuccessRotationDeg;
    if (!agrees[i]) ++disagreeing;
  }
  md << "\nOn the " << cases.size() - disagreeing
     << " pairs whose relation agrees with the log's own GMapping-corrected poses (within 100 mm and 2 deg; "
        "a "
        "diagnostic, not the benchmark):\n\n| method | success | trans mm median | rot deg median "
        "|\n|---|---|---|---|\n";
  for (const MethodRun& r : runs) {
    if (!r.available) continue;
    std::vector<PairOutcome> subset;
    for (std::size_t i = 0; i < cases.size() && i < r.outcomes.size(); ++i) {
      if (agrees[i]) subset.push_back(r.outcomes[i]);
    }
    const Summary s = summarize(subset);
    md << "| " << r.name << " | " << detail::strprintf("%.1f", 100.0 * s.success_rate) << " % ("
       << s.successes << "/" << s.pairs << ") | " << stat_text(1, s.trans_mm.median) << " | "
       << stat_text(2, s.rot_deg.median) << " |\n";
  }
  md << "\n![error distributions](errors.svg)\n\n## Pairs drawn\n\n";
  const char* why[] = {"the pair nearest to the median translation error of ", "the worst pair of "};
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    md << "- `pair_" << k << ".svg`: pair " << drawn[k] << ", ";
    if (k < 2) {
      md << why[k] << runs.back().name;
    } else {
      md << "the worst pair of another method";
    }
    md << "\n\n  ![pair " << drawn[k] << "](pair_" << k << ".svg)\n";
  }
  md << "\n## Pairs that failed\n\nEvery pair that failed for at least one method. \"log vs truth\": how far "
        "the "
        "relative pose computed from the log's own (GMapping-corrected) poses is from the relation; it is "
        "beyond the "
        "success bounds on "
     << disagreeing << " of the " << cases.size()
     << " pairs evaluated. Where it is, and every method fails alike, the relation is the suspect.\n\n"
        "| pair | ref->query | guess error mm / deg | log vs truth mm / deg |";
  for (const MethodRun& r : runs) {
    if (r.available) md << " " << r.name << " mm / deg |";
  }
  md << "\n|---|---|---|---|";
  for (const MethodRun& r : runs) {
    if (r.available) md << "---|";
  }
  md << "\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    bool any_failed = false;
    for (const MethodRun& r : runs)
      any_failed |= r.available && i < r.outcomes.size() && !r.outcomes[i].success;
    if (!any_failed) continue;
    const PairCase& c = cases[i];
    md << "| " << i << " | " << c.pair.reference_scan << "->" << c.pair.query_scan << " | "
       << detail::strprintf("%.0f", translation_error_mm(c.guess, c.pair.truth)) << " / "
       << detail::strprintf("%.1f", rotation_error_deg(c.guess, c.pair.truth)) << " | ";
    const algo::Pose2 lp = log_relative_pose(in.log->scans, c.pair);
    md << detail::strprintf("%.0f", translation_error_mm(lp, c.pair.truth)) << " / "
       << detail::strprintf("%.1f", rotation_error_deg(lp, c.pair.truth)) << " |";
    for (const MethodRun& r : runs) {
      if (!r.available) continue;
      const PairOutcome& o = r.outcomes[i];
      if (o.estimated) {
        md << " " << detail::strprintf("%.0f", o.trans_err_mm) << " / "
           << detail::strprintf("%.2f", o.rot_err_deg) << (o.success ? "" : " **x**") << " |";
      } else {
        md << " " << o.error << " |";
      }
    }
    md << "\n";
  }
  md << "\nCite: R. Kümmerle et al., \"On measuring the accuracy of SLAM algorithms\", Autonomous Robots "
        "27(4), "
        "2009 (the relations and the corrected logs).\n";

  std::ofstream f(dir + "/report.md", std::ios::binary);
  if (f) f << md.str();
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    *error = "cannot write " + dir + "/report.md";
    return false;
  }
  return true;
}

}  // namespace hybridloc::carmen
