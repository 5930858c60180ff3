// Text, JSON and TSV output of an evaluation. Host code.
#pragma once

#include <string>
#include <vector>

#include "hybridloc/carmen/eval.h"

namespace hybridloc::carmen {

// "default: 111 pairs, success 95.5 % (106), trans_mm median .. mean .. p95 .., rot_deg .., ms median .."
// or "pcl-icp: unavailable (reason)".
// Statistics over no estimate at all read "no pose from any pair"; pairs without an estimate are
// counted by cause.
std::string summary_line(const MethodRun& run);
// Pairs without an estimate, by cause: "110 invalid argument, 1 non-finite estimate"; "none".
std::string failure_counts(const MethodRun& run);

// Header and one line per pair: scans, then error / time of every method.
std::string pair_table_header(const std::vector<std::string>& method_names);
std::string pair_table_line(std::size_t index, const PairCase& c,
                            const std::vector<const PairOutcome*>& outcomes);

// {"<method>": {"pairs", "success_rate", "trans_mm": {"median", "mean", "p95"}, "rot_deg": {..}, "ms": {..},
//  "estimated", "setup_ms": {..}}, ...} (a statistic over no estimate is null); an unavailable method:
//  {"available": false, "reason": ".."}.
std::string to_json(const std::vector<MethodRun>& runs);
bool write_json(const std::string& path, const std::vector<MethodRun>& runs, std::string* error);

// One row per (pair, method): ids, truth, guess, estimate, errors, times, status.
bool write_tsv(const std::string& path, const Log& log, const std::vector<Relation>& relations,
               const std::vector<PairCase>& cases, const std::vector<MethodRun>& runs, std::string* error);

}  // namespace hybridloc::carmen
