// The hybridloc-carmen command line (host code):
//   hybridloc-carmen eval --log FILE --relations FILE [--time-offset S] [--match-tolerance S]
//       [--sigma X_MM,Y_MM,DEG] [--seed N] [--max-pairs N] [--peer pcl-icp] [--json FILE] [--out FILE.tsv]
//       [--report DIR] [--variant default|paper|both] [--fine KEY=VALUE,...] [--max-range M] [--ablation]
//       [--quiet]
//   hybridloc-carmen info --log FILE [--relations FILE --time-offset S --match-tolerance S]
// `eval` prints one line per pair (unless --quiet), then one summary per method; the
// last line printed is the summary of our primary variant (default, unless only paper runs).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/carmen/eval.h"

namespace hybridloc::carmen {

struct EvalCommand {
  std::string log_path;
  std::string relations_path;
  MatchOptions match;
  Sigma sigma;
  std::uint64_t seed = 1;     // noise of the guesses, and FinePoseConfig::seed
  std::size_t max_pairs = 0;  // 0: every pair
  bool peer_pcl_icp = false;
  std::string json_path;
  std::string tsv_path;
  std::string report_dir;
  double max_range_m = 0.0;  // 0: what the log declares (scan_points.h)
  bool quiet = false;
  bool ablation = false;  // also run "default-filter": the default filter's estimate before refinement
  // Variants run, the primary last.
  std::vector<algo::FineVariant> variants = {algo::FineVariant::kPaper, algo::FineVariant::kDefault};
  algo::FinePoseConfig fine;  // knobs for every variant (--fine); variant and seed are set per run
  std::string command_line;   // for the report
};

std::string usage();

// Parses the arguments after "eval". False with a message for a bad or missing argument.
bool parse_eval_args(const std::vector<std::string>& args, EvalCommand* out, std::string* error);
// "X_MM,Y_MM,DEG", each finite and >= 0.
bool parse_sigma(const std::string& text, Sigma* out, std::string* error);
// "key=value[,key=value...]" with keys samples, max_iterations, e_x_mm, e_y_mm, e_theta_deg, rho, K,
// d_threshold_mm, default_rho, default_K, default_d_threshold_mm.
bool apply_fine_settings(const std::string& text, algo::FinePoseConfig* config, std::string* error);

// Runs the evaluation; returns the process exit code (0 ok, 1 a file or run error).
int run_eval(const EvalCommand& command, std::ostream& out, std::ostream& err);

// The whole program: dispatches on argv[1]; exit code 2 for a usage error.
int carmen_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace hybridloc::carmen
