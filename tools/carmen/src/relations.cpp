// Ground-truth relations: the reader (strict, file:line errors) and their matching to the scans of a log.
#include "hybridloc/carmen/relations.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <utility>

#include "text_fields.h"

namespace hybridloc::carmen {

namespace {

constexpr std::size_t kRelationFields = 8;
// A relative pose beyond this is no relation between two scans of one building (and would not stay
// finite in mm).
constexpr double kMaxOffsetM = 1.0e6;

// Index of the scan nearest to time t_s (relations' time base), or -1 when none is within tolerance.
// `sorted` holds (ipc_timestamp + offset, scan index) sorted by time then index.
long nearest_scan(const std::vector<std::pair<double, std::size_t>>& sorted, double t_s, double tolerance_s) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(t_s, std::size_t{0}));
  long best = -1;
  double best_d = 0.0;
  auto consider = [&](std::vector<std::pair<double, std::size_t>>::const_iterator c) {
    const double d = std::fabs(c->first - t_s);
    if (d > tolerance_s) return;
    if (best < 0 || d < best_d || (d == best_d && c->second < static_cast<std::size_t>(best))) {
      best = static_cast<long>(c->second);
      best_d = d;
    }
  };
  // Every scan within tolerance lies in a contiguous run around the insertion point.
  for (auto c = it; c != sorted.end() && c->first - t_s <= tolerance_s; ++c) consider(c);
  for (auto c = it; c != sorted.begin();) {
    --c;
    if (t_s - c->first > tolerance_s) break;
    consider(c);
  }
  return best;
}

}  // namespace

bool parse_relations(std::istream& in, const std::string& source, std::vector<Relation>* out,
                     ParseError* error) {
  out->clear();
  std::string line;
  std::vector<std::string_view> f;
  std::size_t number = 0;
  static const char* const kNames[] = {"t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"};
  while (std::getline(in, line)) {
    ++number;
    detail::split_fields(line, &f);
    if (f.empty() || f[0][0] == '#') continue;
    if (f.size() != kRelationFields) {
      *error = ParseError{
          source, number,
          "relation: expected 8 fields (t1 t2 x y z roll pitch yaw), found " + std::to_string(f.size())};
      return false;
    }
    Relation r;
    r.line = number;
    double* const values[] = {&r.t1_s, &r.t2_s,     &r.x_m,       &r.y_m,
                              &r.z_m,  &r.roll_rad, &r.pitch_rad, &r.yaw_rad};
    for (std::size_t i = 0; i < kRelationFields; ++i) {
      if (!detail::parse_double(f[i], values[i])) {
        *error = ParseError{source, number,
                            std::string("relation: ") + kNames[i] + " (field " + std::to_string(i + 1) +
                                ") is not a number: '" + std::string(f[i].substr(0, 24)) + "'"};
        return false;
      }
    }
    if (std::fabs(r.x_m) > kMaxOffsetM || std::fabs(r.y_m) > kMaxOffsetM || std::fabs(r.z_m) > kMaxOffsetM) {
      *error = ParseError{source, number, "relation: x, y, z must be within [-1e6, 1e6] m"};
      return false;
    }
    out->push_back(r);
  }
  if (in.bad()) {
    *error = ParseError{source, number + 1, "read error"};
    return false;
  }
  return true;
}

bool read_relations(const std::string& path, std::vector<Relation>* out, ParseError* error) {
  std::string text;
  std::string message;
  if (!detail::read_text_file(path, &text, &message)) {
    out->clear();
    *error = ParseError{path, 0, message};
    return false;
  }
  std::istringstream in(std::move(text));
  return parse_relations(in, path, out, error);
}

algo::Pose2 log_relative_pose(const std::vector<LaserScan>& scans, const ScanPair& pair) {
  const LaserScan& a = scans[pair.reference_scan];
  const LaserScan& b = scans[pair.query_scan];
  const algo::Pose2 pa{1000.0 * a.x_m, 1000.0 * a.y_m, a.theta_rad};
  const algo::Pose2 pb{1000.0 * b.x_m, 1000.0 * b.y_m, b.theta_rad};
  return algo::compose(algo::inverse(pa), pb);
}

MatchResult match_relations(const std::vector<LaserScan>& scans, const std::vector<Relation>& relations,
                            const MatchOptions& options) {
  std::vector<std::pair<double, std::size_t>> sorted;
  sorted.reserve(scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    sorted.emplace_back(scans[i].ipc_timestamp_s + options.time_offset_s, i);
  }
  std::sort(sorted.begin(), sorted.end());
  MatchResult m;
  m.relations = relations.size();
  for (std::size_t i = 0; i < relations.size(); ++i) {
    const long a = nearest_scan(sorted, relations[i].t1_s, options.tolerance_s);
    const long b = nearest_scan(sorted, relations[i].t2_s, options.tolerance_s);
    if (a < 0 || b < 0) continue;
    ++m.matched;
    if (a == b) {
      ++m.same_scan;
      continue;
    }
    m.pairs.push_back(
        ScanPair{i, static_cast<std::size_t>(a), static_cast<std::size_t>(b), relations[i].planar()});
  }
  return m;
}

}  // namespace hybridloc::carmen
