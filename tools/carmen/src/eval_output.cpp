#include "hybridloc/carmen/eval_output.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "text_fields.h"

namespace hybridloc::carmen {

namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  return detail::strprintf("%.6g", v);
}

std::string json_stats(const Stats& s) {
  return "{\"median\": " + json_number(s.median) + ", \"mean\": " + json_number(s.mean) +
         ", \"p95\": " + json_number(s.p95) + "}";
}

bool write_text(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  if (f) f << text;
  if (f) f.close();  // a full disk shows here, not before
  if (!f) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace

std::string summary_line(const MethodRun& run) {
  if (!run.available) return run.name + ": unavailable (" + run.unavailable_reason + ")";
  const Summary& s = run.summary;
  std::ostringstream o;
  o << run.name << ": " << s.pairs << " pairs, success " << detail::strprintf("%.1f", 100.0 * s.success_rate)
    << " % (" << s.successes << ")";
  if (s.estimated != s.pairs)
    o << ", " << (s.pairs - s.estimated) << " without estimate (" << failure_counts(run) << ")";
  if (s.estimated == 0) {
    o << ", no pose from any pair";
    return o.str();
  }
  o << ", trans_mm median " << detail::strprintf("%.1f", s.trans_mm.median) << " mean "
    << detail::strprintf("%.1f", s.trans_mm.mean) << " p95 " << detail::strprintf("%.1f", s.trans_mm.p95)
    << ", rot_deg median " << detail::strprintf("%.2f", s.rot_deg.median) << " mean "
    << detail::strprintf("%.2f", s.rot_deg.mean) << " p95 " << detail::strprintf("%.2f", s.rot_deg.p95)
    << ", ms median " << detail::strprintf("%.2f", s.ms.median) << " (wall "
    << detail::strprintf("%.2f", s.wall_ms.median) << ", setup "
    << detail::strprintf("%.2f", s.setup_ms.median) << ")";
  return o.str();
}

std::string failure_counts(const MethodRun& run) {
  std::vector<std::pair<std::string, std::size_t>> counts;  // in order of first appearance
  for (const PairOutcome& o : run.outcomes) {
    if (o.estimated) continue;
    auto it = counts.begin();
    while (it != counts.end() && it->first != o.error) ++it;
    if (it == counts.end()) {
      counts.push_back({o.error, 1});
    } else {
      ++it->second;
    }
  }
  std::string out;
  for (const auto& [cause, n] : counts) out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + cause;
  return out.empty() ? "none" : out;
}

std::string pair_table_header(const std::vector<std::string>& method_names) {
  std::string h = "pair  ref->query  true(x_mm y_mm deg)      guess error";
  for (const std::string& n : method_names) h += "  | " + n + ": trans_mm rot_deg ms";
  return h;
}

std::string pair_table_line(std::size_t index, const PairCase& c,
                            const std::vector<const PairOutcome*>& outcomes) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%4zu  %4zu->%-4zu  %7.0f %7.0f %7.2f  %6.0f %5.2f", index,
                c.pair.reference_scan, c.pair.query_scan, c.pair.truth.x_mm, c.pair.truth.y_mm,
                algo::rad_to_deg(c.pair.truth.theta_rad), translation_error_mm(c.guess, c.pair.truth),
                rotation_error_deg(c.guess, c.pair.truth));
  std::string line = buf;
  for (const PairOutcome* o : outcomes) {
    if (o == nullptr) continue;
    if (o->estimated) {
      std::snprintf(buf, sizeof(buf), "  | %7.1f %6.2f %6.2f%s", o->trans_err_mm, o->rot_err_deg, o->ms,
                    o->success ? " " : "*");
    } else {
      std::snprintf(buf, sizeof(buf), "  | failed: %s", o->error.c_str());
    }
    line += buf;
  }
  return line;
}

std::string to_json(const std::vector<MethodRun>& runs) {
  std::string j = "{\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const MethodRun& r = runs[i];
    j += "  " + json_string(r.name) + ": ";
    if (!r.available) {
      j += "{\"available\": false, \"reason\": " + json_string(r.unavailable_reason) + "}";
    } else {
      const Summary& s = r.summary;
      j += "{\"pairs\": " + std::to_string(s.pairs) + ", \"success_rate\": " + json_number(s.success_rate) +
           ", \"trans_mm\": " + json_stats(s.trans_mm) + ", \"rot_deg\": " + json_stats(s.rot_deg) +
           ", \"ms\": " + json_stats(s.ms) + ", \"estimated\": " + std::to_string(s.estimated) +
           ", \"wall_ms\": " + json_stats(s.wall_ms) + ", \"setup_ms\": " + json_stats(s.setup_ms) + "}";
    }
    j += i + 1 < runs.size() ? ",\n" : "\n";
  }
  return j + "}\n";
}

bool write_json(const std::string& path, const std::vector<MethodRun>& runs, std::string* error) {
  return write_text(path, to_json(runs), error);
}

bool write_tsv(const std::string& path, const Log& log, const std::vector<Relation>& relations,
               const std::vector<PairCase>& cases, const std::vector<MethodRun>& runs, std::string* error) {
  std::ostringstream o;
  o << "method\tpair\trelation_line\tt1_s\tt2_s\tref_scan\tquery_scan\tref_log_line\tquery_log_line\t"
       "ref_points\tquery_points\ttrue_x_mm\ttrue_y_mm\ttrue_theta_deg\tguess_x_mm\tguess_y_mm\tguess_theta_"
       "deg\t"
       "log_vs_truth_mm\tlog_vs_truth_deg\test_x_mm\test_y_mm\test_theta_deg\ttrans_err_mm\trot_err_"
       "deg\tms\twall_ms\tsetup_ms\tsuccess\tstatus\n";
  char buf[512];
  for (const MethodRun& r : runs) {
    if (!r.available) continue;
    for (std::size_t i = 0; i < cases.size() && i < r.outcomes.size(); ++i) {
      const PairCase& c = cases[i];
      const PairOutcome& e = r.outcomes[i];
      const Relation& rel = relations[c.pair.relation];
      std::snprintf(
          buf, sizeof(buf),
          "%s\t%zu\t%zu\t%.6f\t%.6f\t%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t%.2f\t%.2f\t%.4f\t%.2f\t%.2f\t%.4f\t",
          r.name.c_str(), i, rel.line, rel.t1_s, rel.t2_s, c.pair.reference_scan, c.pair.query_scan,
          log.scans[c.pair.reference_scan].line, log.scans[c.pair.query_scan].line, c.reference_mm.size(),
          c.query_mm.size(), c.pair.truth.x_mm, c.pair.truth.y_mm, algo::rad_to_deg(c.pair.truth.theta_rad),
          c.guess.x_mm, c.guess.y_mm, algo::rad_to_deg(c.guess.theta_rad));
      o << buf;
      const algo::Pose2 lp = log_relative_pose(log.scans, c.pair);
      std::snprintf(buf, sizeof(buf), "%.2f\t%.4f\t", translation_error_mm(lp, c.pair.truth),
                    rotation_error_deg(lp, c.pair.truth));
      o << buf;
      if (e.estimated) {
        std::snprintf(buf, sizeof(buf), "%.2f\t%.2f\t%.4f\t%.3f\t%.4f\t%.4f\t%.4f\t%.4f\t%d\tok\n",
                      e.estimate.x_mm, e.estimate.y_mm, algo::rad_to_deg(e.estimate.theta_rad),
                      e.trans_err_mm, e.rot_err_deg, e.ms, e.wall_ms, e.setup_ms, e.success ? 1 : 0);
      } else {
        std::snprintf(buf, sizeof(buf), "\t\t\t\t\t%.4f\t%.4f\t%.4f\t0\t%s\n", e.ms, e.wall_ms, e.setup_ms,
                      e.error.c_str());
      }
      o << buf;
    }
  }
  return write_text(path, o.str(), error);
}

}  // namespace hybridloc::carmen
