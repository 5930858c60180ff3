// The hybridloc-carmen command line: arguments range-checked, the eval and info runs, exit codes.
#include "hybridloc/carmen/eval_cli.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "hybridloc/algo/config.h"
#include "hybridloc/carmen/eval_output.h"
#include "hybridloc/carmen/fine_pose_aligner.h"
#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/pcl_icp.h"
#include "hybridloc/carmen/relations.h"
#include "hybridloc/carmen/report.h"
#include "text_fields.h"

namespace hybridloc::carmen {

namespace {

// Ranges of the command-line values (docs/carmen.md): every value is checked before use.
constexpr double kMaxTimeOffsetS = 1.0e10;  // beyond year 2286
constexpr double kMaxToleranceS = 3600.0;
constexpr double kMaxRangeM = 1000.0;
constexpr double kMaxSigmaMm = 10000.0;
constexpr double kMaxSigmaDeg = 180.0;
constexpr std::uint64_t kMaxPairs = 1000000000;

std::string shown(const std::string& text) {
  return text.size() > 32 ? "'" + text.substr(0, 32) + "...'" : "'" + text + "'";
}

bool parse_number(const std::string& flag, const std::string& text, double* out, std::string* error) {
  if (!detail::parse_double(text, out)) {
    *error = flag + ": not a number: " + shown(text);
    return false;
  }
  return true;
}

bool parse_number_in(const std::string& flag, const std::string& text, double lo, double hi, bool lo_open,
                     double* out, std::string* error) {
  if (!parse_number(flag, text, out, error)) return false;
  if (*out < lo || *out > hi || (lo_open && *out <= lo)) {
    *error = flag + ": " + shown(text) + " is outside " + (lo_open ? "(" : "[") +
             detail::strprintf("%g", lo) + ", " + detail::strprintf("%g", hi) + "]";
    return false;
  }
  return true;
}

bool parse_unsigned(const std::string& flag, const std::string& text, std::uint64_t* out,
                    std::string* error) {
  std::size_t v = 0;
  if (!detail::parse_count(text, static_cast<std::size_t>(1e12), &v)) {
    *error = flag + ": not a whole number in [0, 10^12]: " + shown(text);
    return false;
  }
  *out = v;
  return true;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t p = s.find(sep, start);
    parts.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return parts;
}

// Reads the log and the relations and matches them.
bool load(const std::string& log_path, const std::string& relations_path, const MatchOptions& match, Log* log,
          std::vector<Relation>* relations, MatchResult* result, std::ostream& err) {
  ParseError pe;
  if (!read_log(log_path, log, &pe)) {
    err << "error: " << pe.to_string() << "\n";
    return false;
  }
  if (relations_path.empty()) return true;
  if (!read_relations(relations_path, relations, &pe)) {
    err << "error: " << pe.to_string() << "\n";
    return false;
  }
  *result = match_relations(log->scans, *relations, match);
  return true;
}

int run_info(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  EvalCommand c;
  std::string error;
  bool good = true;
  for (std::size_t i = 0; good && i < args.size(); i += 2) {
    const std::string& flag = args[i];
    if (i + 1 >= args.size()) {
      error = flag + " needs a value";
      good = false;
    } else if (flag == "--log") {
      c.log_path = args[i + 1];
    } else if (flag == "--relations") {
      c.relations_path = args[i + 1];
    } else if (flag == "--time-offset") {
      good = parse_number_in(flag, args[i + 1], -kMaxTimeOffsetS, kMaxTimeOffsetS, false,
                             &c.match.time_offset_s, &error);
    } else if (flag == "--match-tolerance") {
      good = parse_number_in(flag, args[i + 1], 0.0, kMaxToleranceS, false, &c.match.tolerance_s, &error);
    } else if (flag == "--max-range") {
      good = parse_number_in(flag, args[i + 1], 0.0, kMaxRangeM, true, &c.max_range_m, &error);
    } else {
      error = "info: unknown option '" + flag + "'";
      good = false;
    }
  }
  if (!good) {
    err << "error: " << error << "\n" << usage();
    return 2;
  }
  if (c.log_path.empty()) {
    err << "error: info needs --log FILE\n" << usage();
    return 2;
  }
  Log log;
  std::vector<Relation> relations;
  MatchResult m;
  if (!load(c.log_path, c.relations_path, c.match, &log, &relations, &m, err)) return 1;
  std::size_t beams[2] = {0, 0};
  std::size_t points = 0;
  const PointOptions po{c.max_range_m > 0.0 ? c.max_range_m : declared_max_range_m(log),
                        kDefaultNoReturnMarginM};
  std::vector<algo::Point2> pts;
  for (const LaserScan& s : log.scans) {
    beams[0] = beams[0] == 0 ? s.ranges_m.size() : std::min(beams[0], s.ranges_m.size());
    beams[1] = std::max(beams[1], s.ranges_m.size());
    pts.clear();
    scan_points_mm(s, po, &pts);
    points += pts.size();
  }
  out << c.log_path << ": " << log.lines << " lines, " << log.params.size() << " PARAM, " << log.scans.size()
      << " FLASER (" << beams[0] << (beams[1] != beams[0] ? "-" + std::to_string(beams[1]) : std::string())
      << " beams), " << log.rear_scans.size() << " RLASER, " << log.odometry.size() << " ODOM, "
      << log.comment_lines << " comment lines";
  for (const auto& kv : log.skipped_messages) out << ", " << kv.second << " " << kv.first << " skipped";
  out << "\nmax range " << po.max_range_m << " m: ";
  if (log.scans.empty()) {
    out << "no FLASER scan, no returns\n";
  } else {
    out << static_cast<double>(points) / static_cast<double>(log.scans.size())
        << " returns per scan on average\n";
  }
  if (!c.relations_path.empty()) {
    out << c.relations_path << ": " << m.relations << " relations, " << m.matched << " matched, "
        << m.same_scan << " on the same scan, " << m.pairs.size() << " pairs\n";
  }
  out.flush();
  if (!out) {
    err << "error: cannot write to standard output\n";
    return 1;
  }
  return 0;
}

}  // namespace

std::string usage() {
  return "usage:\n"
         "  hybridloc-carmen eval --log FILE --relations FILE [--time-offset S] [--match-tolerance S]\n"
         "      [--sigma X_MM,Y_MM,DEG] [--seed N] [--max-pairs N] [--peer pcl-icp] [--json FILE]\n"
         "      [--out FILE.tsv] [--report DIR] [--variant default|paper|both] [--fine KEY=VALUE,...]\n"
         "      [--max-range M] [--ablation] [--quiet]\n"
         "  hybridloc-carmen info --log FILE [--relations FILE] [--time-offset S] [--match-tolerance S]\n"
         "defaults: time offset 0 s, tolerance 0.006 s, sigma 100,100,5, seed 1, all pairs, both variants,\n"
         "max range from the log's PARAM robot_front_laser_max or 81.91 m (use --max-range 50 for ACES).\n"
         "--fine keys (applied to every variant): samples [1, 1024], max_iterations [1, 1000],\n"
         "  e_x_mm e_y_mm [0, 10000], e_theta_deg [0, 180], rho default_rho [0, 100],\n"
         "  K default_K (0, 1e6], d_threshold_mm default_d_threshold_mm (0, 1e5].\n"
         "ranges: --sigma X,Y in [0, 10000] mm and DEG in [0, 180]; --time-offset |S| <= 1e10;\n"
         "  --match-tolerance [0, 3600] s; --max-range (0, 1000] m; --seed, --max-pairs whole numbers.\n"
         "--ablation adds default-filter: the default variant's filter estimate before its refinement.\n"
         "  hybridloc-carmen [COMMAND] --help | -h | --version\n";
}

bool parse_sigma(const std::string& text, Sigma* out, std::string* error) {
  const std::vector<std::string> parts = split(text, ',');
  double v[3] = {0, 0, 0};
  if (parts.size() != 3) {
    *error = "--sigma: expected X_MM,Y_MM,DEG, got '" + text + "'";
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    const double hi = i < 2 ? kMaxSigmaMm : kMaxSigmaDeg;
    if (!detail::parse_double(parts[static_cast<std::size_t>(i)], &v[i]) || v[i] < 0.0 || v[i] > hi) {
      *error = "--sigma: X_MM,Y_MM must be numbers in [0, 10000] and DEG in [0, 180], got " + shown(text);
      return false;
    }
  }
  *out = Sigma{v[0], v[1], v[2]};
  return true;
}

bool apply_fine_settings(const std::string& text, algo::FinePoseConfig* c, std::string* error) {
  struct Range {
    const char* key;
    double lo, hi;
    bool lo_open, whole;
  };
  static const Range kRanges[] = {
      {"samples", 1, static_cast<double>(algo::kMaxParticles), false, true},
      {"max_iterations", 1, static_cast<double>(algo::kMaxFineIterations), false, true},
      {"e_x_mm", 0, kMaxSigmaMm, false, false},
      {"e_y_mm", 0, kMaxSigmaMm, false, false},
      {"e_theta_deg", 0, 180, false, false},
      {"rho", 0, 100, false, false},
      {"default_rho", 0, 100, false, false},
      {"K", 0, 1e6, true, false},
      {"default_K", 0, 1e6, true, false},
      {"d_threshold_mm", 0, 1e5, true, false},
      {"default_d_threshold_mm", 0, 1e5, true, false},
  };
  for (const std::string& kv : split(text, ',')) {
    const std::size_t eq = kv.find('=');
    double v = 0.0;
    if (eq == std::string::npos || !detail::parse_double(kv.substr(eq + 1), &v)) {
      *error = "--fine: expected KEY=NUMBER, got " + shown(kv);
      return false;
    }
    const std::string key = kv.substr(0, eq);
    const Range* range = nullptr;
    for (const Range& r : kRanges) {
      if (key == r.key) range = &r;
    }
    if (range == nullptr) {
      *error = "--fine: unknown key " + shown(key);
      return false;
    }
    if (v < range->lo || v > range->hi || (range->lo_open && v <= range->lo) ||
        (range->whole && v != std::floor(v))) {
      *error = "--fine: " + key + " must be " + (range->whole ? "a whole number " : "") + "in " +
               (range->lo_open ? "(" : "[") + detail::strprintf("%g", range->lo) + ", " +
               detail::strprintf("%g", range->hi) + "], got " + shown(kv.substr(eq + 1));
      return false;
    }
    if (key == "samples") {
      c->samples = static_cast<std::uint16_t>(v);
    } else if (key == "max_iterations") {
      c->max_iterations = static_cast<std::uint16_t>(v);
    } else if (key == "e_x_mm") {
      c->e_x_mm = v;
    } else if (key == "e_y_mm") {
      c->e_y_mm = v;
    } else if (key == "e_theta_deg") {
      c->e_theta_rad = algo::deg_to_rad(v);
    } else if (key == "rho") {
      c->rho = v;
    } else if (key == "K") {
      c->K = v;
    } else if (key == "d_threshold_mm") {
      c->d_threshold_mm = v;
    } else if (key == "default_rho") {
      c->default_rho = v;
    } else if (key == "default_K") {
      c->default_K = v;
    } else if (key == "default_d_threshold_mm") {
      c->default_d_threshold_mm = v;
    }
  }
  return true;
}

bool parse_eval_args(const std::vector<std::string>& args, EvalCommand* c, std::string* error) {
  *c = EvalCommand{};
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--quiet") {
      c->quiet = true;
      continue;
    }
    if (flag == "--ablation") {
      c->ablation = true;
      continue;
    }
    if (i + 1 >= args.size()) {
      *error = flag.rfind("--", 0) == 0 ? flag + " needs a value" : "unexpected argument '" + flag + "'";
      return false;
    }
    const std::string& v = args[++i];
    std::uint64_t u = 0;
    if (flag == "--log") {
      c->log_path = v;
    } else if (flag == "--relations") {
      c->relations_path = v;
    } else if (flag == "--time-offset") {
      if (!parse_number_in(flag, v, -kMaxTimeOffsetS, kMaxTimeOffsetS, false, &c->match.time_offset_s, error))
        return false;
    } else if (flag == "--match-tolerance") {
      if (!parse_number_in(flag, v, 0.0, kMaxToleranceS, false, &c->match.tolerance_s, error)) return false;
    } else if (flag == "--sigma") {
      if (!parse_sigma(v, &c->sigma, error)) return false;
    } else if (flag == "--seed") {
      if (!parse_unsigned(flag, v, &c->seed, error)) return false;
    } else if (flag == "--max-pairs") {
      if (!parse_unsigned(flag, v, &u, error)) return false;
      if (u > kMaxPairs) {
        *error = "--max-pairs: at most 10^9";
        return false;
      }
      c->max_pairs = static_cast<std::size_t>(u);
    } else if (flag == "--peer") {
      if (v != kPclIcpName) {
        *error = "--peer: unknown peer '" + v + "' (known: pcl-icp)";
        return false;
      }
      c->peer_pcl_icp = true;
    } else if (flag == "--json") {
      c->json_path = v;
    } else if (flag == "--out") {
      c->tsv_path = v;
    } else if (flag == "--report") {
      c->report_dir = v;
    } else if (flag == "--variant") {
      if (v == "both") {
        c->variants = {algo::FineVariant::kPaper, algo::FineVariant::kDefault};
      } else if (v == "default") {
        c->variants = {algo::FineVariant::kDefault};
      } else if (v == "paper") {
        c->variants = {algo::FineVariant::kPaper};
      } else {
        *error = "--variant: expected default, paper or both, got '" + v + "'";
        return false;
      }
    } else if (flag == "--fine") {
      if (!apply_fine_settings(v, &c->fine, error)) return false;
    } else if (flag == "--max-range") {
      if (!parse_number_in(flag, v, 0.0, kMaxRangeM, true, &c->max_range_m, error)) return false;
    } else {
      *error = "unknown option '" + flag + "'";
      return false;
    }
  }
  if (c->log_path.empty() || c->relations_path.empty()) {
    *error = "eval needs --log FILE and --relations FILE";
    return false;
  }
  return true;
}

int run_eval(const EvalCommand& c, std::ostream& out, std::ostream& err) {
  Log log;
  std::vector<Relation> relations;
  MatchResult match;
  if (!load(c.log_path, c.relations_path, c.match, &log, &relations, &match, err)) return 1;
  const PointOptions points{c.max_range_m > 0.0 ? c.max_range_m : declared_max_range_m(log),
                            kDefaultNoReturnMarginM};
  const std::vector<PairCase> cases = make_cases(log, match, c.sigma, c.seed, c.max_pairs, points);
  out << detail::strprintf(
      "%zu scans, %zu relations: %zu matched (offset %.3f s, tolerance %.4f s), %zu on the same scan "
      "skipped, %zu pairs; evaluating %zu at sigma (%.0f mm, %.0f mm, %.1f deg), seed %llu\n",
      log.scans.size(), match.relations, match.matched, c.match.time_offset_s, c.match.tolerance_s,
      match.same_scan, match.pairs.size(), cases.size(), c.sigma.x_mm, c.sigma.y_mm, c.sigma.theta_deg,
      static_cast<unsigned long long>(c.seed));
  if (cases.empty()) {  // nothing to measure: say why, and do not report a success rate of nothing
    std::string why;
    if (log.scans.empty()) {
      why = c.log_path + " has no FLASER scan (" + std::to_string(log.lines) + " lines read)";
    } else if (relations.empty()) {
      why = c.relations_path + " has no relation";
    } else if (match.matched == 0) {
      why =
          "no relation has both ends within the tolerance of a scan (check --time-offset and "
          "--match-tolerance)";
    } else {
      why = "every matched relation has both ends on the same scan";
    }
    err << "error: nothing to evaluate: " << why << "\n";
    return 1;
  }
  char buf[256];

  // Aligners: the non-primary variants, then the peer, then the primary (printed last).
  std::vector<std::unique_ptr<Aligner>> owned;
  std::vector<Aligner*> aligners;
  std::vector<MethodRun> unavailable;
  auto add_variant = [&](algo::FineVariant v) {
    algo::FinePoseConfig config = c.fine;
    config.variant = v;
    config.seed = c.seed;
    owned.push_back(std::make_unique<FinePoseAligner>(config));
    aligners.push_back(owned.back().get());
  };
  for (std::size_t i = 0; i + 1 < c.variants.size(); ++i) add_variant(c.variants[i]);
  if (c.ablation) {
    algo::FinePoseConfig config = c.fine;
    config.variant = algo::FineVariant::kDefault;
    config.seed = c.seed;
    owned.push_back(std::make_unique<FinePoseAligner>(config, FinePoseAligner::Output::kFilterPose));
    aligners.push_back(owned.back().get());
  }
  std::string peer_note;
  if (c.peer_pcl_icp) {
    std::string reason;
    PclIcpOptions options;
    std::unique_ptr<Aligner> icp = make_pcl_icp_aligner(options, &reason);
    if (icp) {
      std::snprintf(buf, sizeof(buf),
                    "%s IterativeClosestPoint (%.0f mm correspondence distance, %d iterations)",
                    pcl_version().c_str(), options.max_correspondence_mm, options.max_iterations);
      peer_note = buf;
      owned.push_back(std::move(icp));
      aligners.push_back(owned.back().get());
    } else {
      MethodRun r;
      r.name = kPclIcpName;
      r.available = false;
      r.unavailable_reason = reason;
      unavailable.push_back(r);
    }
  }
  add_variant(c.variants.back());

  std::vector<std::string> names;
  for (Aligner* a : aligners) names.push_back(a->name());
  if (!c.quiet) out << pair_table_header(names) << "   (* = not a success)\n";
  std::vector<MethodRun> runs =
      evaluate(cases, aligners, [&](std::size_t i, const std::vector<const PairOutcome*>& o) {
        if (!c.quiet) out << pair_table_line(i, cases[i], o) << "\n";
      });
  // Unavailable peers go before the primary, which stays last.
  runs.insert(runs.end() - 1, unavailable.begin(), unavailable.end());
  if (!peer_note.empty()) out << "peer: " << peer_note << "\n";
  for (const MethodRun& r : runs) out << summary_line(r) << "\n";

  std::string error;
  const MethodRun& primary = runs.back();
  if (!c.json_path.empty() && !write_json(c.json_path, runs, &error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  if (!c.tsv_path.empty() && !write_tsv(c.tsv_path, log, relations, cases, runs, &error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  if (!c.report_dir.empty()) {
    ReportInput in;
    in.command = c.command_line;
    in.log_path = c.log_path;
    in.relations_path = c.relations_path;
    in.match = c.match;
    in.sigma = c.sigma;
    in.seed = c.seed;
    in.peer_note = peer_note;
    in.log = &log;
    in.relations = &relations;
    in.match_result = &match;
    in.cases = &cases;
    in.runs = &runs;
    if (!write_report(c.report_dir, in, &error)) {
      err << "error: " << error << "\n";
      return 1;
    }
  }
  out.flush();
  if (!out) {
    err << "error: cannot write the results to standard output\n";
    return 1;
  }
  if (primary.summary.estimated == 0) {
    err << "error: nothing measured: " << primary.name << " gave no estimate for any of the " << cases.size()
        << " pairs (" << failure_counts(primary) << ")\n";
    return 1;
  }
  return 0;
}

int carmen_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (argc < 2) {
    err << usage();
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  // --help or -h anywhere (`hybridloc-carmen eval --help` too): the usage on stdout. (--version: main.cpp.)
  bool help = command == "--help" || command == "-h" || command == "help";
  for (const std::string& a : args) help = help || a == "--help" || a == "-h";
  if (help) {
    out << usage();
    return 0;
  }
  if (command == "info") return run_info(args, out, err);
  if (command != "eval") {
    err << "error: unknown command '" << command << "'\n" << usage();
    return 2;
  }
  EvalCommand c;
  std::string error;
  if (!parse_eval_args(args, &c, &error)) {
    err << "error: " << error << "\n" << usage();
    return 2;
  }
  for (int i = 0; i < argc; ++i) c.command_line += (i ? " " : "") + std::string(argv[i]);
  return run_eval(c, out, err);
}

}  // namespace hybridloc::carmen
