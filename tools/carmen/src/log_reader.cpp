// Reader of CARMEN laser logs: PARAM, FLASER/RLASER and ODOM lines, strictly, with file:line errors.
#include "hybridloc/carmen/log.h"

#include <cmath>
#include <sstream>
#include <string_view>

#include "hybridloc/carmen/scan_points.h"
#include "text_fields.h"

namespace hybridloc::carmen {

namespace {

using Fields = std::vector<std::string_view>;

// Fields after the beams of a laser line: x y theta odom_x odom_y odom_theta ipc_timestamp host
// logger_timestamp.
constexpr std::size_t kLaserTrailingFields = 9;
constexpr std::size_t kOdomFields = 9;
// Larger beam counts are "not a whole number" rather than "unsupported" (no overflow).
constexpr std::size_t kMaxCountValue = 1000000000;
// Ranges are kept as float: a reading beyond this is refused rather than turned into infinity.
constexpr double kMaxRangeValueM = 1.0e6;

std::string quoted(std::string_view s) {
  constexpr std::size_t kMaxShown = 24;
  std::string q = "'";
  q.append(s.substr(0, kMaxShown));
  if (s.size() > kMaxShown) q += "...";
  q += "'";
  return q;
}

// Reads fields[first..first+count) as numbers into out[]; names[] name them for errors.
bool read_numbers(const Fields& f, std::size_t first, const char* const* names, double* const* out,
                  std::size_t count, const char* tag, std::string* error) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!detail::parse_double(f[first + i], out[i])) {
      *error = std::string(tag) + ": " + names[i] + " (field " + std::to_string(first + i) +
               ") is not a number: " + quoted(f[first + i]);
      return false;
    }
  }
  return true;
}

bool parse_laser(const Fields& f, const char* tag, LaserScan* scan, std::string* error) {
  if (f.size() < 2) {
    *error = std::string(tag) + ": missing beam count";
    return false;
  }
  std::size_t n = 0;
  if (!detail::parse_count(f[1], kMaxCountValue, &n)) {
    *error = std::string(tag) + ": beam count " + quoted(f[1]) + " is not a whole number";
    return false;
  }
  BeamGeometry geometry;
  if (!beam_geometry(n, &geometry)) {
    *error = std::string(tag) + ": unsupported beam count " + std::to_string(n) +
             " (the angular step is defined for 180, 181, 360 or 361 beams)";
    return false;
  }
  const std::size_t expected = 1 + n + kLaserTrailingFields;  // fields after the tag
  if (f.size() - 1 != expected) {
    *error = std::string(tag) + ": " + std::to_string(n) + " beams need " + std::to_string(expected) +
             " fields after the tag (count, ranges, x y theta odom_x odom_y odom_theta ipc_timestamp host "
             "logger_timestamp), found " +
             std::to_string(f.size() - 1) +
             (f.size() - 1 < expected ? " (truncated line or wrong beam count)" : " (wrong beam count)");
    return false;
  }
  scan->ranges_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (!detail::parse_double(f[2 + i], &r)) {
      *error = std::string(tag) + ": range " + std::to_string(i) + " (field " + std::to_string(2 + i) +
               ") is not a number: " + quoted(f[2 + i]);
      return false;
    }
    if (std::fabs(r) > kMaxRangeValueM) {  // beyond any laser, and beyond a float
      *error = std::string(tag) + ": range " + std::to_string(i) + " (field " + std::to_string(2 + i) +
               ") is outside [-1e6, 1e6] m: " + quoted(f[2 + i]);
      return false;
    }
    scan->ranges_m[i] = static_cast<float>(r);
  }
  const std::size_t p = 2 + n;
  static const char* const kNames[] = {"x", "y", "theta", "odom_x", "odom_y", "odom_theta", "ipc_timestamp"};
  double* const values[] = {&scan->x_m,
                            &scan->y_m,
                            &scan->theta_rad,
                            &scan->odom_x_m,
                            &scan->odom_y_m,
                            &scan->odom_theta_rad,
                            &scan->ipc_timestamp_s};
  if (!read_numbers(f, p, kNames, values, 7, tag, error)) return false;
  scan->host = std::string(f[p + 7]);
  static const char* const kLogger[] = {"logger_timestamp"};
  double* const logger[] = {&scan->logger_timestamp_s};
  return read_numbers(f, p + 8, kLogger, logger, 1, tag, error);
}

bool parse_odom(const Fields& f, Odometry* o, std::string* error) {
  if (f.size() - 1 != kOdomFields) {
    *error = "ODOM: expected " + std::to_string(kOdomFields) +
             " fields after the tag (x y theta tv rv accel ipc_timestamp host logger_timestamp), found " +
             std::to_string(f.size() - 1);
    return false;
  }
  static const char* const kNames[] = {"x", "y", "theta", "tv", "rv", "accel", "ipc_timestamp"};
  double* const values[] = {&o->x_m,      &o->y_m,        &o->theta_rad,      &o->tv_m_s,
                            &o->rv_rad_s, &o->accel_m_s2, &o->ipc_timestamp_s};
  if (!read_numbers(f, 1, kNames, values, 7, "ODOM", error)) return false;
  o->host = std::string(f[8]);
  static const char* const kLogger[] = {"logger_timestamp"};
  double* const logger[] = {&o->logger_timestamp_s};
  return read_numbers(f, 9, kLogger, logger, 1, "ODOM", error);
}

bool parse_param(const Fields& f, Param* p, std::string* error) {
  const std::size_t n = f.size() - 1;
  if (n != 2 && n != 4) {
    *error = "PARAM: expected 'name value' or 'name value host timestamp', found " + std::to_string(n) +
             " fields after the tag";
    return false;
  }
  if (n == 4) {
    double t = 0.0;
    if (!detail::parse_double(f[4], &t)) {
      *error = "PARAM: timestamp (field 4) is not a number: " + quoted(f[4]);
      return false;
    }
  }
  p->name = std::string(f[1]);
  p->value = std::string(f[2]);
  return true;
}

}  // namespace

std::string ParseError::to_string() const {
  std::string s = source.empty() ? std::string("<input>") : source;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + message;
}

const Param* Log::param(const std::string& name) const {
  for (auto it = params.rbegin(); it != params.rend(); ++it) {
    if (it->name == name) return &*it;
  }
  return nullptr;
}

bool parse_log(std::istream& in, const std::string& source, Log* out, ParseError* error) {
  *out = Log{};
  std::string line;
  Fields fields;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    out->lines = number;
    detail::split_fields(line, &fields);
    if (fields.empty() || fields[0][0] == '#') {
      ++out->comment_lines;
      continue;
    }
    const std::string_view tag = fields[0];
    std::string message;
    bool good = true;
    if (tag == "FLASER" || tag == "RLASER") {
      LaserScan scan;
      scan.line = number;
      good = parse_laser(fields, tag == "FLASER" ? "FLASER" : "RLASER", &scan, &message);
      if (good) (tag == "FLASER" ? out->scans : out->rear_scans).push_back(std::move(scan));
    } else if (tag == "ODOM") {
      Odometry o;
      o.line = number;
      good = parse_odom(fields, &o, &message);
      if (good) out->odometry.push_back(std::move(o));
    } else if (tag == "PARAM") {
      Param p;
      p.line = number;
      good = parse_param(fields, &p, &message);
      if (good) out->params.push_back(std::move(p));
    } else {
      ++out->skipped_messages[tag.size() > 32 ? std::string(tag.substr(0, 32)) + "..." : std::string(tag)];
    }
    if (!good) {
      *error = ParseError{source, number, message};
      return false;
    }
  }
  if (in.bad()) {
    *error = ParseError{source, number + 1, "read error"};
    return false;
  }
  return true;
}

bool read_log(const std::string& path, Log* out, ParseError* error) {
  std::string text;
  std::string message;
  if (!detail::read_text_file(path, &text, &message)) {
    *out = Log{};
    *error = ParseError{path, 0, message};
    return false;
  }
  std::istringstream in(std::move(text));
  return parse_log(in, path, out, error);
}

}  // namespace hybridloc::carmen
