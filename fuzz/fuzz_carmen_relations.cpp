// Ground-truth relations (tools/carmen): arbitrary bytes read or are refused with a message naming
// a line; every relation read is finite, and matching it to a small fixed log gives counts and
// scan indices that are consistent.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "hybridloc/carmen/relations.h"

using namespace hybridloc;
using namespace hybridloc::carmen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<Relation> relations;
  ParseError error;
  if (!parse_relations(in, "fuzz.relations", &relations, &error)) {
    fuzz::require(error.line >= 1 && !error.message.empty() && error.message.size() < 400);
    return 0;
  }
  for (const Relation& r : relations) {
    fuzz::require(std::isfinite(r.t1_s) && std::isfinite(r.t2_s) && std::isfinite(r.x_m) &&
                  std::isfinite(r.yaw_rad));
  }
  // Scans at 0, 1, 1, 2.5 and 10 s (a tie included).
  std::vector<LaserScan> scans(5);
  const double times[] = {0.0, 1.0, 1.0, 2.5, 10.0};
  for (std::size_t i = 0; i < scans.size(); ++i) scans[i].ipc_timestamp_s = times[i];
  MatchOptions options;
  options.tolerance_s = 0.5;
  const MatchResult m = match_relations(scans, relations, options);
  fuzz::require(m.relations == relations.size() && m.matched <= m.relations && m.same_scan <= m.matched);
  fuzz::require(m.pairs.size() == m.matched - m.same_scan);
  for (const ScanPair& p : m.pairs) {
    fuzz::require(p.relation < relations.size() && p.reference_scan < scans.size() &&
                  p.query_scan < scans.size());
    fuzz::require(p.reference_scan != p.query_scan && p.reference_scan != 2 &&
                  p.query_scan != 2);  // ties: earlier
  }
  return 0;
}
