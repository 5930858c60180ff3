// The recording file (recording_file.h, docs/recording-format.md): one record a line, read front to back
// with every reference checked against what came before; the first problem ends the parse as
// "line N: message".
#include "hybridloc/mapping/recording_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping {
namespace {

constexpr const char* kHeaderWord = "hybridloc-recording";
constexpr std::size_t kVersion = 1;
// Limits that keep a hostile file from making the reader allocate without bound or echo long input in
// its messages (also in docs/recording-format.md).
constexpr std::size_t kMaxFieldBytes = 64;    // any one field of a record
constexpr std::size_t kMaxSourceBytes = 256;  // the text of the 'source' record
constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;
constexpr std::size_t kMaxLabelBytes = algo::kLabelCapacity - 1;
constexpr std::size_t kMaxScanPoints = algo::kMaxScanPoints;
constexpr std::size_t kFeatureValues = 6 + algo::kDescriptorDim;  // VIEW STRENGTH LABEL X Y Z d1..dK
constexpr const char* kUnlabelled = "-";

// Degrees and radians in long double. algo::deg_to_rad in double cannot reach about a fifth of the
// double radian values (near them the degree values are spaced wider than 180/pi radian steps), so the
// file would not read back bit-exactly; in the extended precision of x86-64 and aarch64 every finite
// angle has a decimal degree value of at most 17 digits that converts back to exactly it.
double rad_from_deg(long double deg) {
  return static_cast<double>(deg * static_cast<long double>(algo::kPi) / 180.0L);
}
long double deg_from_rad(double rad) {
  return static_cast<long double>(rad) * 180.0L / static_cast<long double>(algo::kPi);
}

// "1 scan", "2 scans".
std::string count_of(std::size_t n, const char* thing) {
  return std::to_string(n) + ' ' + thing + (n == 1 ? "" : "s");
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// Number syntax: [+-] then digits with an optional fraction (or only a fraction: ".5"), then an optional
// exponent. Rules out what strtod would also take: hexadecimal, "inf", "nan", leading blanks.
bool decimal_syntax(const std::string& t) {
  const char* p = t.c_str();
  if (*p == '+' || *p == '-') ++p;
  const char* const mantissa = p;
  while (is_digit(*p)) ++p;
  bool digits = p != mantissa;
  if (*p == '.') {
    const char* const fraction = ++p;
    while (is_digit(*p)) ++p;
    digits = digits || p != fraction;
  }
  if (!digits) return false;
  if (*p == 'e' || *p == 'E') {
    ++p;
    if (*p == '+' || *p == '-') ++p;
    const char* const exponent = p;
    while (is_digit(*p)) ++p;
    if (p == exponent) return false;
  }
  return *p == '\0';
}

bool names_infinity_or_nan(const std::string& t) {
  std::string w = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? t.substr(1) : t;
  for (char& c : w) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return w == "inf" || w == "infinity" || w == "nan";
}

// A token that write_recording can put in a record and the reader gives back unchanged.
bool is_token(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c == 0x7f || c == '#') return false;
  }
  return true;
}

// One record: its fields, its line number, and the first thing wrong with it.
class Record {
 public:
  Record(std::size_t line, std::vector<std::string> fields) : line_(line), fields_(std::move(fields)) {}

  const std::string& operator[](std::size_t i) const { return fields_[i]; }
  std::size_t values() const { return fields_.size() - 1; }  // fields after the record's name
  std::size_t line() const { return line_; }
  const std::string& error() const { return error_; }

  bool fail(const std::string& what) {
    if (error_.empty()) error_ = "line " + std::to_string(line_) + ": " + what;
    return false;
  }

  bool need_values(std::size_t n, const std::string& usage) {
    if (values() == n) return true;
    return fail("'" + fields_[0] + "' needs " + count_of(n, "value") + " (" + usage + "), got " +
                std::to_string(values()));
  }

  // Field i as a finite double (a syntax and range check for the other kinds too).
  bool real(std::size_t i, const std::string& name, double* out) {
    const std::string& t = fields_[i];
    if (names_infinity_or_nan(t)) return fail(name + ": '" + t + "' is not a finite number");
    if (!decimal_syntax(t)) return fail(name + ": '" + t + "' is not a number");
    const double v = std::strtod(t.c_str(), nullptr);  // underflow is fine: a tiny value is a value
    if (!std::isfinite(v)) return fail(name + ": '" + t + "' is out of range");
    *out = v;
    return true;
  }

  // Field i as a float, read as a float (not through a double: the text of a float gives it back).
  bool single(std::size_t i, const std::string& name, float* out) {
    double ignored = 0.0;
    if (!real(i, name, &ignored)) return false;
    const float v = std::strtof(fields_[i].c_str(), nullptr);
    if (!std::isfinite(v)) return fail(name + ": '" + fields_[i] + "' is out of range for a float");
    *out = v;
    return true;
  }

  bool angle(std::size_t i, const std::string& name, double* out_rad) {
    double ignored = 0.0;
    if (!real(i, name, &ignored)) return false;  // |degrees| <= DBL_MAX: the radians are finite
    *out_rad = rad_from_deg(std::strtold(fields_[i].c_str(), nullptr));
    return true;
  }

  // Field i as a count or index: decimal digits only. Values too large for anything saturate (the
  // caller's range check then names the field's text).
  bool whole(std::size_t i, const std::string& name, std::size_t* out) {
    const std::string& t = fields_[i];
    std::size_t v = 0;
    for (char c : t) {
      if (!is_digit(c)) return fail(name + ": '" + t + "' is not a whole number");
      v = v > (std::size_t{1} << 40) ? v : v * 10 + static_cast<std::size_t>(c - '0');
    }
    if (t.empty()) return fail(name + ": '' is not a whole number");
    *out = v;
    return true;
  }

  bool label(std::size_t i, std::string* out) {
    const std::string& t = fields_[i];
    if (t.size() > kMaxLabelBytes) {
      return fail("LABEL: '" + t + "' is " + std::to_string(t.size()) + " bytes long; a label is at most " +
                  std::to_string(kMaxLabelBytes) + " bytes");
    }
    *out = t == kUnlabelled ? std::string() : t;
    return true;
  }

 private:
  std::size_t line_;
  std::vector<std::string> fields_;
  std::string error_;
};

struct ParseState {
  bool header = false;
  bool source = false;
  bool origin = false;
  std::unordered_map<std::string, std::size_t> node_lines;  // node name -> the line that gave it
};

bool parse_header(Record& rec, ParseState* st) {
  if (st->header) return rec.fail(std::string("second '") + kHeaderWord + "' header");
  if (!rec.need_values(1, "VERSION")) return false;
  std::size_t version = 0;
  if (!rec.whole(1, "VERSION", &version)) return false;
  if (version != kVersion) {
    return rec.fail("version " + rec[1] + " is not supported (this reader reads version " +
                    std::to_string(kVersion) + ")");
  }
  st->header = true;
  return true;
}

bool parse_scan(Record& rec, Recording* r) {
  if (rec.values() < 4) {
    return rec.fail("'scan' needs X_MM Y_MM THETA_DEG N and N points (x y), got " +
                    std::to_string(rec.values()) + " values");
  }
  RecordedScan scan;
  std::size_t n = 0;
  if (!rec.real(1, "X_MM", &scan.odometry.x_mm) || !rec.real(2, "Y_MM", &scan.odometry.y_mm) ||
      !rec.angle(3, "THETA_DEG", &scan.odometry.theta_rad) || !rec.whole(4, "N", &n)) {
    return false;
  }
  if (n > kMaxScanPoints) {
    return rec.fail("scan has " + rec[4] + " points; a scan holds at most " + std::to_string(kMaxScanPoints) +
                    " (algo::kMaxScanPoints)");
  }
  const std::size_t coordinates = rec.values() - 4;
  if (coordinates != 2 * n) {
    return rec.fail("scan: N is " + std::to_string(n) + ", so " + std::to_string(2 * n) +
                    " coordinates must follow, got " + std::to_string(coordinates));
  }
  scan.points_mm.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string point = std::to_string(k + 1);
    if (!rec.single(5 + 2 * k, "x" + point, &scan.points_mm[k].x_mm) ||
        !rec.single(6 + 2 * k, "y" + point, &scan.points_mm[k].y_mm)) {
      return false;
    }
  }
  r->scans.push_back(std::move(scan));
  return true;
}

bool parse_node(Record& rec, Recording* r, ParseState* st) {
  if (!rec.need_values(2, "NAME SCAN_INDEX")) return false;
  RecordedNode node;
  node.name = rec[1];
  if (node.name.size() > kMaxRecordedNameBytes) {
    return rec.fail("node name '" + node.name + "' is " + std::to_string(node.name.size()) +
                    " bytes long; a node name is at most " + std::to_string(kMaxRecordedNameBytes) +
                    " bytes");
  }
  const auto seen = st->node_lines.find(node.name);
  if (seen != st->node_lines.end()) {
    return rec.fail("node name '" + node.name + "' is used twice (first on line " +
                    std::to_string(seen->second) + ")");
  }
  if (!rec.whole(2, "SCAN_INDEX", &node.scan)) return false;
  if (node.scan >= r->scans.size()) {
    return rec.fail("node '" + node.name + "': scan " + rec[2] + " does not exist yet (" +
                    count_of(r->scans.size(), "scan") + " so far; a node comes after its scan)");
  }
  st->node_lines.emplace(node.name, rec.line());
  r->nodes.push_back(std::move(node));
  return true;
}

bool parse_origin(Record& rec, Recording* r, ParseState* st) {
  if (st->origin) return rec.fail("second 'origin' (the first node's pose in the map frame is given once)");
  if (!rec.need_values(3, "X_MM Y_MM THETA_DEG")) return false;
  if (!rec.real(1, "X_MM", &r->origin.x_mm) || !rec.real(2, "Y_MM", &r->origin.y_mm) ||
      !rec.angle(3, "THETA_DEG", &r->origin.theta_rad)) {
    return false;
  }
  st->origin = true;
  return true;
}

bool parse_region(Record& rec, Recording* r) {
  if (r->nodes.empty()) return rec.fail("'region' before any 'node' (a region belongs to the last node)");
  RecordedNode& node = r->nodes.back();
  if (!node.region_mm.empty()) return rec.fail("node '" + node.name + "' has a second 'region'");
  if (rec.values() % 2 != 0) {
    return rec.fail("region: an odd number of coordinates (" + std::to_string(rec.values()) +
                    "); vertices are x y pairs");
  }
  const std::size_t n = rec.values() / 2;
  if (n < 3)
    return rec.fail("region: " + std::to_string(n) + (n == 1 ? " vertex" : " vertices") +
                    "; a region needs at least 3");
  if (n > algo::kMaxRegionVertices) {
    return rec.fail("region: " + std::to_string(n) + " vertices; a region holds at most " +
                    std::to_string(algo::kMaxRegionVertices) + " (algo::kMaxRegionVertices)");
  }
  std::vector<algo::Point2> region(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string v = std::to_string(k + 1);
    if (!rec.single(1 + 2 * k, "x" + v, &region[k].x_mm) ||
        !rec.single(2 + 2 * k, "y" + v, &region[k].y_mm)) {
      return false;
    }
  }
  node.region_mm = std::move(region);
  return true;
}

bool parse_view(Record& rec, Recording* r) {
  if (r->nodes.empty()) return rec.fail("'view' before any 'node' (a view belongs to the last node)");
  if (rec.values() != 2 && rec.values() != 3) {
    return rec.fail("'view' needs 2 or 3 values (PAN_DEG TILT_DEG [SCAN_INDEX]), got " +
                    std::to_string(rec.values()));
  }
  RecordedNode& node = r->nodes.back();
  RecordedView view;
  if (!rec.angle(1, "PAN_DEG", &view.pan_rad) || !rec.angle(2, "TILT_DEG", &view.tilt_rad)) return false;
  // Without SCAN_INDEX the view was taken standing at the node point (RecordedView::kAtNodePoint).
  if (rec.values() == 3) {
    if (!rec.whole(3, "SCAN_INDEX", &view.scan)) return false;
    if (view.scan >= r->scans.size()) {
      return rec.fail("view: scan " + rec[3] + " does not exist yet (" + count_of(r->scans.size(), "scan") +
                      " so far; a node comes after the scans its views name)");
    }
  }
  node.views.push_back(view);
  return true;
}

bool parse_feature(Record& rec, Recording* r) {
  if (r->nodes.empty()) return rec.fail("'feature' before any 'node' (a feature belongs to the last node)");
  if (!rec.need_values(kFeatureValues,
                       "VIEW STRENGTH LABEL X Y Z d1..d" + std::to_string(algo::kDescriptorDim)))
    return false;
  RecordedNode& node = r->nodes.back();
  RecordedFeature f;
  if (!rec.whole(1, "VIEW", &f.view)) return false;
  if (f.view >= node.views.size()) {
    return rec.fail("feature: VIEW " + rec[1] + " is out of range: node '" + node.name + "' has " +
                    count_of(node.views.size(), "view") + " so far");
  }
  algo::Point3& p = f.feature.position_mm;
  if (!rec.single(2, "STRENGTH", &f.strength) || !rec.label(3, &f.label) || !rec.single(4, "X", &p.x_mm) ||
      !rec.single(5, "Y", &p.y_mm) || !rec.single(6, "Z", &p.z_mm)) {
    return false;
  }
  for (std::size_t k = 0; k < algo::kDescriptorDim; ++k) {
    if (!rec.single(7 + k, "d" + std::to_string(k + 1), &f.feature.descriptor.v[k])) return false;
  }
  node.features.push_back(std::move(f));
  return true;
}

// One line: checked for bytes that are not text, split into fields (a '#' ends them), and parsed.
bool parse_line(const std::string& line, std::size_t line_no, Recording* r, ParseState* st,
                std::string* error) {
  const std::string where = "line " + std::to_string(line_no) + ": ";
  for (std::size_t i = 0; i < line.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(line[i]);
    if ((c < 0x20 && !is_space(static_cast<char>(c))) || c == 0x7f) {
      char what[64];
      std::snprintf(what, sizeof what, "byte 0x%02x at column %zu is not text", c, i + 1);
      *error = where + what;
      return false;
    }
  }
  const std::string text = line.substr(0, line.find('#'));
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < text.size();) {
    if (is_space(text[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && !is_space(text[end])) ++end;
    fields.push_back(text.substr(i, end - i));
    i = end;
  }
  if (fields.empty()) return true;

  if (fields[0] == "source") {  // the rest of the line, as it is, but for the spaces around it
    if (!st->header) {
      *error = where + "the file must begin with the header '" + kHeaderWord + " 1', got 'source'";
      return false;
    }
    if (st->source) {
      *error = where + "second 'source' record";
      return false;
    }
    const std::size_t begin = text.find("source") + 6;
    const std::size_t first = text.find_first_not_of(" \t\r\v\f", begin);
    if (first == std::string::npos) {
      *error = where + "'source' needs a text (what was mapped)";
      return false;
    }
    const std::size_t last = text.find_last_not_of(" \t\r\v\f");
    if (last + 1 - first > kMaxSourceBytes) {
      *error = where + "the source text is " + std::to_string(last + 1 - first) +
               " bytes long; it is at most " + std::to_string(kMaxSourceBytes) + " bytes";
      return false;
    }
    r->source = text.substr(first, last + 1 - first);
    st->source = true;
    return true;
  }

  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].size() > kMaxFieldBytes) {
      *error = where + "field " + std::to_string(i + 1) + " is " + std::to_string(fields[i].size()) +
               " bytes long; a field is at most " + std::to_string(kMaxFieldBytes) + " bytes";
      return false;
    }
  }
  Record rec(line_no, std::move(fields));
  const std::string& name = rec[0];
  bool ok = false;
  if (name == kHeaderWord) {
    ok = parse_header(rec, st);
  } else if (!st->header) {
    ok = rec.fail(std::string("the file must begin with the header '") + kHeaderWord + " 1', got '" + name +
                  "'");
  } else if (name == "scan") {
    ok = parse_scan(rec, r);
  } else if (name == "node") {
    ok = parse_node(rec, r, st);
  } else if (name == "view") {
    ok = parse_view(rec, r);
  } else if (name == "origin") {
    ok = parse_origin(rec, r, st);
  } else if (name == "region") {
    ok = parse_region(rec, r);
  } else if (name == "feature") {
    ok = parse_feature(rec, r);
  } else {
    ok = rec.fail("unknown record '" + name + "'");
  }
  if (!ok) *error = rec.error();
  return ok;
}

// Appends the shortest text of v that reads back as exactly v.
void append_double(std::string* out, double v) {
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  *out += buf;
}
void append_float(std::string* out, float v) {
  char buf[40];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  *out += buf;
}
// The degrees of an angle: the shortest text that converts back to exactly these radians.
void append_angle(std::string* out, double rad) {
  const long double deg = deg_from_rad(rad);
  char buf[48];
  for (int digits = 15; digits <= 21; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*Lg", digits, deg);
    if (rad_from_deg(std::strtold(buf, nullptr)) == rad) break;
  }
  *out += buf;
}

void append_scan(std::string* out, const RecordedScan& s) {
  *out += "scan ";
  append_double(out, s.odometry.x_mm);
  *out += ' ';
  append_double(out, s.odometry.y_mm);
  *out += ' ';
  append_angle(out, s.odometry.theta_rad);
  *out += ' ';
  *out += std::to_string(s.points_mm.size());
  for (const algo::Point2& p : s.points_mm) {
    *out += ' ';
    append_float(out, p.x_mm);
    *out += ' ';
    append_float(out, p.y_mm);
  }
  *out += '\n';
}

void append_node(std::string* out, const RecordedNode& n) {
  *out += "node " + n.name + ' ' + std::to_string(n.scan) + '\n';
  if (!n.region_mm.empty()) {
    *out += "region";
    for (const algo::Point2& v : n.region_mm) {
      *out += ' ';
      append_float(out, v.x_mm);
      *out += ' ';
      append_float(out, v.y_mm);
    }
    *out += '\n';
  }
  for (const RecordedView& v : n.views) {
    *out += "view ";
    append_angle(out, v.pan_rad);
    *out += ' ';
    append_angle(out, v.tilt_rad);
    if (v.scan != RecordedView::kAtNodePoint) *out += ' ' + std::to_string(v.scan);  // taken at a station
    *out += '\n';
  }
  for (const RecordedFeature& f : n.features) {
    *out += "feature " + std::to_string(f.view) + ' ';
    append_float(out, f.strength);
    *out += ' ';
    *out += f.label.empty() ? std::string(kUnlabelled) : f.label;
    for (float c : {f.feature.position_mm.x_mm, f.feature.position_mm.y_mm, f.feature.position_mm.z_mm}) {
      *out += ' ';
      append_float(out, c);
    }
    for (float d : f.feature.descriptor.v) {
      *out += ' ';
      append_float(out, d);
    }
    *out += '\n';
  }
}

bool finite_angle(double rad) {
  return std::isfinite(rad) && std::isfinite(algo::rad_to_deg(rad));
}

// What parse_recording(format_recording(r)) needs of r to give back r: "what is wrong", or empty.
std::string unwritable(const Recording& r) {
  const std::string& s = r.source;
  if (s.size() > kMaxSourceBytes) {
    return "the source text is " + std::to_string(s.size()) + " bytes long; it is at most " +
           std::to_string(kMaxSourceBytes) + " bytes";
  }
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f || c == '#') return "the source text holds a '#' or a byte that is not text";
  }
  if (!s.empty() && (s.front() == ' ' || s.back() == ' '))
    return "the source text begins or ends with a space";

  if (!std::isfinite(r.origin.x_mm) || !std::isfinite(r.origin.y_mm) || !finite_angle(r.origin.theta_rad)) {
    return "the origin pose is not finite";
  }
  for (std::size_t i = 0; i < r.scans.size(); ++i) {
    const RecordedScan& scan = r.scans[i];
    const std::string what = "scan " + std::to_string(i) + ": ";
    if (!std::isfinite(scan.odometry.x_mm) || !std::isfinite(scan.odometry.y_mm) ||
        !finite_angle(scan.odometry.theta_rad)) {
      return what + "the odometry pose is not finite";
    }
    if (scan.points_mm.size() > kMaxScanPoints) {
      return what + std::to_string(scan.points_mm.size()) + " points; a scan holds at most " +
             std::to_string(kMaxScanPoints) + " (algo::kMaxScanPoints)";
    }
    for (std::size_t k = 0; k < scan.points_mm.size(); ++k) {
      if (!algo::is_finite(scan.points_mm[k])) return what + "point " + std::to_string(k) + " is not finite";
    }
  }

  std::unordered_map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < r.nodes.size(); ++i) {
    const RecordedNode& n = r.nodes[i];
    if (!is_token(n.name) || n.name.size() > kMaxRecordedNameBytes) {
      return "node " + std::to_string(i) + ": the name '" + n.name + "' is not 1 to " +
             std::to_string(kMaxRecordedNameBytes) + " bytes without spaces, '#' or control bytes";
    }
    const std::string what = "node '" + n.name + "': ";
    if (!names.emplace(n.name, i).second) return what + "the name is used twice";
    if (n.scan >= r.scans.size()) {
      return what + "scan " + std::to_string(n.scan) + " is not in the recording (" +
             count_of(r.scans.size(), "scan") + ")";
    }
    if (!n.region_mm.empty() && (n.region_mm.size() < 3 || n.region_mm.size() > algo::kMaxRegionVertices)) {
      return what + "a region of " + std::to_string(n.region_mm.size()) + " vertices (3 to " +
             std::to_string(algo::kMaxRegionVertices) + ", algo::kMaxRegionVertices)";
    }
    for (const algo::Point2& v : n.region_mm) {
      if (!algo::is_finite(v)) return what + "a region vertex is not finite";
    }
    for (std::size_t v = 0; v < n.views.size(); ++v) {
      if (!finite_angle(n.views[v].pan_rad) || !finite_angle(n.views[v].tilt_rad)) {
        return what + "view " + std::to_string(v) + ": the angles are not finite";
      }
      if (n.views[v].scan != RecordedView::kAtNodePoint && n.views[v].scan >= r.scans.size()) {
        return what + "view " + std::to_string(v) + ": scan " + std::to_string(n.views[v].scan) +
               " is not in the recording (" + count_of(r.scans.size(), "scan") + ")";
      }
    }
    for (std::size_t k = 0; k < n.features.size(); ++k) {
      const RecordedFeature& f = n.features[k];
      const std::string feature = what + "feature " + std::to_string(k) + ": ";
      if (f.view >= n.views.size()) {
        return feature + "view " + std::to_string(f.view) + " is out of range (" +
               count_of(n.views.size(), "view") + ")";
      }
      if (!f.label.empty() &&
          (!is_token(f.label) || f.label.size() > kMaxLabelBytes || f.label == kUnlabelled)) {
        return feature + "the label '" + f.label + "' is not 1 to " + std::to_string(kMaxLabelBytes) +
               " bytes without spaces, '#' or control bytes (and not '-', which reads back as unlabelled)";
      }
      bool finite = std::isfinite(f.strength) && algo::is_finite(f.feature.position_mm);
      for (float d : f.feature.descriptor.v) finite = finite && std::isfinite(d);
      if (!finite) return feature + "the strength, position or descriptor is not finite";
    }
  }
  return std::string();
}

}  // namespace

std::string format_recording(const Recording& r) {
  std::string out;
  out += std::string(kHeaderWord) + ' ' + std::to_string(kVersion) + '\n';
  out += "# hybridloc mapping recording (docs/recording-format.md). Units: mm, degrees.\n";
  if (!r.source.empty()) out += "source " + r.source + '\n';
  out += "# origin X_MM Y_MM THETA_DEG   (the first node's pose in the map frame)\norigin ";
  append_double(&out, r.origin.x_mm);
  out += ' ';
  append_double(&out, r.origin.y_mm);
  out += ' ';
  append_angle(&out, r.origin.theta_rad);
  out += '\n';
  out += "# scan X_MM Y_MM THETA_DEG N x1 y1 ... xN yN   (odometry pose; points in the robot frame)\n";
  out +=
      "# node NAME SCAN_INDEX, then its region X1 Y1 X2 Y2 ... (map frame), view PAN_DEG TILT_DEG\n"
      "# [SCAN_INDEX: where it was taken, when not at the node point] and\n"
      "# feature VIEW STRENGTH LABEL X Y Z d1..d" +
      std::to_string(algo::kDescriptorDim) + "\n";
  // Each node right after the last scan it names, its own or a view's (scans and nodes both keep
  // their order).
  std::size_t scans_written = 0;
  for (const RecordedNode& n : r.nodes) {
    std::size_t last = n.scan;
    for (const RecordedView& v : n.views) last = std::max(last, scan_of(n, v));
    while (scans_written < r.scans.size() && scans_written <= last)
      append_scan(&out, r.scans[scans_written++]);
    append_node(&out, n);
  }
  while (scans_written < r.scans.size()) append_scan(&out, r.scans[scans_written++]);
  return out;
}

bool parse_recording(const std::string& text, Recording* out, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  err.clear();
  if (out == nullptr) {
    err = "line 0: no output recording given";
    return false;
  }
  Recording r;
  ParseState st;
  std::size_t line_no = 0;
  for (std::size_t begin = 0; begin < text.size();) {
    const std::size_t newline = text.find('\n', begin);
    const std::size_t end = newline == std::string::npos ? text.size() : newline;
    ++line_no;
    if (!parse_line(text.substr(begin, end - begin), line_no, &r, &st, &err)) return false;
    begin = end + 1;
  }
  if (!st.header) {
    err = "line " + std::to_string(line_no == 0 ? 1 : line_no) + ": no '" + kHeaderWord +
          " 1' header (the text holds no records)";
    return false;
  }
  *out = std::move(r);
  return true;
}

bool write_recording(const std::string& path, const Recording& r, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  err.clear();
  const std::string problem = unwritable(r);
  if (!problem.empty()) {
    err = path + ": " + problem;
    return false;
  }
  const std::string text = format_recording(r);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    err = path + ": cannot create: " + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    err = path + ": cannot write: " + std::strerror(written ? errno : write_errno);
    return false;
  }
  return true;
}

bool load_recording(const std::string& path, Recording* out, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  err.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    err = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    err = path + ": cannot read: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    err = path + ": is a directory, not a recording file";
    ::close(fd);
    return false;
  }
  std::string text;
  std::vector<char> buf(std::size_t{1} << 16);
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = path + ": cannot read: " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > kMaxFileBytes) {
      err = path + ": longer than " + std::to_string(kMaxFileBytes >> 20) +
            " MiB, the most a recording file holds";
      ::close(fd);
      return false;
    }
    text.append(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (!parse_recording(text, out, &err)) {
    err = path + ": " + err;
    return false;
  }
  return true;
}

}  // namespace hybridloc::mapping
