// The evaluation report: DIR/report.md with the summary table, DIR/errors.svg
// (cumulative distributions of the translation and rotation errors of every
// method) and DIR/pair_<k>.svg (a few pairs drawn: the reference scan, the query
// scan at each method's estimate and at the truth). Host code.
#pragma once

#include <string>
#include <vector>

#include "hybridloc/carmen/eval.h"
#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/relations.h"

namespace hybridloc::carmen {

struct ReportInput {
  std::string command;  // the command line that produced the run
  std::string log_path;
  std::string relations_path;
  MatchOptions match;
  Sigma sigma;
  std::uint64_t seed = 1;
  std::string peer_note;  // e.g. "PCL 1.13.0 IterativeClosestPoint, 500 mm, 50 iterations"
  const Log* log = nullptr;
  const std::vector<Relation>* relations = nullptr;
  const MatchResult* match_result = nullptr;
  const std::vector<PairCase>* cases = nullptr;
  const std::vector<MethodRun>* runs = nullptr;  // the primary method (ours) last
};

// Indices of the pairs drawn: the primary's median and worst pairs, then each other method's worst.
std::vector<std::size_t> pairs_to_draw(const std::vector<MethodRun>& runs);

// Creates `dir` if needed. False with a message when a file cannot be written.
bool write_report(const std::string& dir, const ReportInput& in, std::string* error);

}  // namespace hybridloc::carmen
