// The world file: a line-oriented text format (docs/world-format.md). Parsing
// never throws and never crashes on bad input: the first problem is reported as
// "FILE:LINE: message" and the function returns false.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "geometry2d.h"
#include "hybridloc/algo/config.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {
namespace {

// Limits that keep a hostile file from making the simulator allocate or loop
// without bound (also documented in docs/world-format.md).
constexpr double kMaxWorldSizeMm = 1.0e6;   // 1 km
constexpr double kMaxCoordinateMm = 1.0e7;  // any x or y in the file
constexpr int kMaxCameraDirections = 36;
constexpr double kMaxClutterPerM = 100.0;
constexpr std::size_t kMaxPolygonVertices = 1000;
constexpr double kMinImageSidePx = 16;  // rendered image size limits
constexpr double kMaxImageSidePx = 4096;
constexpr double kMaxGrayNoiseSigma = 100.0;
constexpr std::size_t kMaxTokenBytes = 64;                  // any one field: a number, a name, KEY=VALUE
constexpr std::size_t kMaxFileBytes = 64u * 1024u * 1024u;  // a world file (the home is 5 KB)

// What the localizer can hold (algo/config.h): a record beyond these would only fail later, when the
// map is built, without naming the record.
constexpr std::size_t kMaxNodes = algo::kMaxNodes;
constexpr std::size_t kMaxRegionVertices = algo::kMaxRegionVertices;
constexpr std::size_t kMaxBeams = algo::kMaxScanPoints;  // over all lasers: one merged scan

// A decimal number as the format allows it: [+-] digits [. digits] [(e|E) [+-] digits], or with the
// digits only after the point. No hexadecimal, no "inf" or "nan", nothing after the last digit.
bool is_decimal(const std::string& t, bool integer_only) {
  std::size_t i = 0;
  const std::size_t n = t.size();
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  if (integer_only) return digits > 0 && i == n;
  if (i < n && t[i] == '.') {
    ++i;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == n;
}

bool is_non_finite_word(std::string t) {
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  for (char& c : t) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return t == "inf" || t == "infinity" || t == "nan";
}

class LineParser {
 public:
  LineParser(const std::string& source, int line, std::vector<std::string> tokens)
      : source_(source), line_(line), tokens_(std::move(tokens)) {}

  const std::vector<std::string>& tokens() const { return tokens_; }
  int line() const { return line_; }
  const std::string& error() const { return error_; }

  bool fail(const std::string& message) {
    if (error_.empty()) error_ = source_ + ":" + std::to_string(line_) + ": " + message;
    return false;
  }

  bool number(std::size_t i, const char* field, double* out) {
    const std::string& t = tokens_[i];
    if (is_non_finite_word(t)) return fail(std::string(field) + ": '" + t + "' is not a finite number");
    if (!is_decimal(t, false))
      return fail(std::string(field) + ": '" + t + "' is not a number (decimal digits only)");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !std::isfinite(v) || errno == ERANGE) {
      return fail(std::string(field) + ": '" + t + "' is not a finite number (out of range)");
    }
    *out = v;
    return true;
  }
  bool number_in(std::size_t i, const char* field, double lo, double hi, double* out) {
    if (!number(i, field, out)) return false;
    if (*out < lo || *out > hi) {
      return fail(std::string(field) + ": " + tokens_[i] + " is outside [" + fmt(lo) + ", " + fmt(hi) + "]");
    }
    return true;
  }
  bool positive(std::size_t i, const char* field, double hi, double* out) {
    if (!number(i, field, out)) return false;
    if (!(*out > 0.0) || *out > hi) {
      return fail(std::string(field) + ": " + tokens_[i] + " must be > 0 and <= " + fmt(hi));
    }
    return true;
  }
  bool integer(std::size_t i, const char* field, long long lo, long long hi, long long* out) {
    const std::string& t = tokens_[i];
    if (!is_decimal(t, true))
      return fail(std::string(field) + ": '" + t + "' is not an integer (decimal digits only)");
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (end != t.c_str() + t.size())
      return fail(std::string(field) + ": '" + t + "' is not an integer (decimal digits only)");
    if (errno == ERANGE || v < lo || v > hi) {
      return fail(std::string(field) + ": " + t + " is outside [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
    }
    *out = v;
    return true;
  }
  bool angle_deg(std::size_t i, const char* field, double* out_rad) {
    double deg = 0.0;
    if (!number_in(i, field, -3600.0, 3600.0, &deg)) return false;
    *out_rad = algo::deg_to_rad(deg);
    return true;
  }
  bool label(std::size_t i, const char* field, std::string* out) {
    const std::string& t = tokens_[i];
    if (t.size() >= algo::kLabelCapacity) {
      return fail(std::string(field) + ": '" + t + "' is longer than " +
                  std::to_string(algo::kLabelCapacity - 1) + " characters");
    }
    *out = t;
    return true;
  }
  // Vertices from tokens [first, end).
  bool polygon(std::size_t first, Polygon* out) {
    const std::size_t count = tokens_.size() - first;
    if (count % 2 != 0)
      return fail("polygon has an odd number of coordinates (" + std::to_string(count) + ")");
    if (count / 2 < 3) return fail("polygon needs at least 3 vertices, got " + std::to_string(count / 2));
    if (count / 2 > kMaxPolygonVertices) {
      return fail("polygon has more than " + std::to_string(kMaxPolygonVertices) + " vertices");
    }
    out->vertices_mm.clear();
    for (std::size_t i = first; i < tokens_.size(); i += 2) {
      Vec2 v;
      if (!number_in(i, "x", -kMaxCoordinateMm, kMaxCoordinateMm, &v.x_mm)) return false;
      if (!number_in(i + 1, "y", -kMaxCoordinateMm, kMaxCoordinateMm, &v.y_mm)) return false;
      out->vertices_mm.push_back(v);
    }
    if (std::fabs(detail::signed_area_mm2(*out)) < 1.0) return fail("polygon has zero area");
    return true;
  }

  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

 private:
  std::string source_;
  int line_;
  std::vector<std::string> tokens_;
  std::string error_;
};

std::vector<std::string> split_tokens(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == '#') break;
    if (c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool need_count(LineParser& p, std::size_t values, const char* usage) {
  const std::size_t got = p.tokens().size() - 1;
  if (got == values) return true;
  return p.fail("'" + p.tokens()[0] + "' needs " + std::to_string(values) + " values (" + usage + "), got " +
                std::to_string(got));
}

bool parse_laser(LineParser& p, LaserSpec* l) {
  if (!need_count(p, 9,
                  "X_MM Y_MM THETA_DEG HEIGHT_MM FOV_DEG STEP_DEG MAX_RANGE_MM NOISE_SIGMA_MM SPURIOUS")) {
    return false;
  }
  if (!p.number_in(1, "X_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &l->mount.x_mm) ||
      !p.number_in(2, "Y_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &l->mount.y_mm) ||
      !p.angle_deg(3, "THETA_DEG", &l->mount.theta_rad) ||
      !p.number_in(4, "HEIGHT_MM", 0.0, kMaxWorldSizeMm, &l->height_mm) ||
      !p.positive(5, "FOV_DEG", 360.0, &l->fov_deg) || !p.positive(6, "STEP_DEG", 360.0, &l->step_deg) ||
      !p.positive(7, "MAX_RANGE_MM", kMaxCoordinateMm, &l->max_range_mm) ||
      !p.number_in(8, "NOISE_SIGMA_MM", 0.0, 1.0e5, &l->noise_sigma_mm) ||
      !p.number_in(9, "SPURIOUS", 0.0, 1.0, &l->spurious_rate)) {
    return false;
  }
  return true;
}

// Beams of one laser, as the simulator casts them: floor(FOV / STEP) + 1.
double laser_beams(const LaserSpec& l) {
  return std::floor(l.fov_deg / l.step_deg + 1e-9) + 1.0;
}

bool parse_camera(LineParser& p, CameraSpec* c) {
  struct Key {
    const char* name;
    double* value;
    double lo, hi;
    bool lo_open;
  };
  double directions = c->directions;
  double width_px = c->image_width_px, height_px = c->image_height_px;
  const Key keys[] = {
      {"directions", &directions, 1, kMaxCameraDirections, false},
      {"hfov_deg", &c->hfov_deg, 0, 179, true},
      {"vfov_deg", &c->vfov_deg, 0, 179, true},
      {"height_mm", &c->height_mm, 0, kMaxWorldSizeMm, false},
      {"max_range_mm", &c->max_range_mm, 0, kMaxCoordinateMm, true},
      {"max_incidence_deg", &c->max_incidence_deg, 0, 90, false},
      {"detection_probability", &c->detection_probability, 0, 1, false},
      {"descriptor_noise", &c->descriptor_noise, 0, 10, false},
      {"focal_px", &c->focal_px, 0, 1e6, true},
      {"baseline_mm", &c->baseline_mm, 0, 1e5, true},
      {"disparity_noise_px", &c->disparity_noise_px, 0, 1e3, false},
      {"pixel_noise_px", &c->pixel_noise_px, 0, 1e3, false},
      {"clutter_per_m", &c->clutter_per_m, 0, kMaxClutterPerM, false},
      {"image_width_px", &width_px, kMinImageSidePx, kMaxImageSidePx, false},
      {"image_height_px", &height_px, kMinImageSidePx, kMaxImageSidePx, false},
      {"cx_px", &c->cx_px, -kMaxImageSidePx, 2 * kMaxImageSidePx, false},
      {"cy_px", &c->cy_px, -kMaxImageSidePx, 2 * kMaxImageSidePx, false},
      {"gray_noise_sigma", &c->gray_noise_sigma, 0, kMaxGrayNoiseSigma, false},
  };
  std::set<std::string> seen;
  for (std::size_t i = 1; i < p.tokens().size(); ++i) {
    const std::string& t = p.tokens()[i];
    const std::size_t eq = t.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == t.size()) {
      return p.fail("camera: '" + t + "' is not KEY=VALUE");
    }
    const std::string key = t.substr(0, eq);
    const Key* k = nullptr;
    for (const Key& candidate : keys) {
      if (key == candidate.name) k = &candidate;
    }
    if (k == nullptr) return p.fail("camera: unknown key '" + key + "'");
    if (!seen.insert(key).second) return p.fail("camera: key '" + key + "' given twice");
    LineParser value(std::string(), 0, {t.substr(eq + 1)});
    double v = 0.0;
    if (!value.number(0, key.c_str(), &v))
      return p.fail("camera: " + key + ": '" + t.substr(eq + 1) + "' is not a number");
    if (v < k->lo || v > k->hi || (k->lo_open && v <= k->lo)) {
      return p.fail("camera: " + key + "=" + t.substr(eq + 1) + " is outside " + (k->lo_open ? "(" : "[") +
                    LineParser::fmt(k->lo) + ", " + LineParser::fmt(k->hi) + "]");
    }
    const bool integral = k->value == &directions || k->value == &width_px || k->value == &height_px;
    if (integral && v != std::floor(v)) return p.fail("camera: " + key + " must be an integer");
    *k->value = v;
  }
  c->directions = static_cast<int>(directions);
  c->image_width_px = static_cast<int>(width_px);
  c->image_height_px = static_cast<int>(height_px);
  // The principal point defaults to the centre of the image size given.
  if (seen.count("cx_px") == 0) c->cx_px = 0.5 * (c->image_width_px - 1);
  if (seen.count("cy_px") == 0) c->cy_px = 0.5 * (c->image_height_px - 1);
  return true;
}

bool parse_object(LineParser& p, ObjectSpec* o) {
  const std::size_t got = p.tokens().size() - 1;
  if (got < 11 || got > 13) {
    return p.fail(
        "'object' needs 11 values (LABEL KIND X_MM Y_MM BASE_Z_MM YAW_DEG WIDTH_MM DEPTH_MM HEIGHT_MM "
        "FEATURES SEED) and optional 'texture=FILE' and 'absent', got " +
        std::to_string(got));
  }
  bool absent = false, textured = false;
  for (std::size_t i = 12; i <= got; ++i) {
    const std::string& t = p.tokens()[i];
    if (t == "absent" && !absent) {
      absent = true;
    } else if (t.rfind("texture=", 0) == 0 && !textured) {
      textured = true;
      o->texture = t.substr(8);
      if (o->texture.empty()) return p.fail("object: texture= needs a file name");
    } else {
      return p.fail(
          "'object' needs 11 values (LABEL KIND X_MM Y_MM BASE_Z_MM YAW_DEG WIDTH_MM DEPTH_MM HEIGHT_MM "
          "FEATURES SEED) and optional 'texture=FILE' and 'absent' (each at most once), got '" +
          t + "'");
    }
  }
  if (!p.label(1, "LABEL", &o->label)) return false;
  const std::string& kind = p.tokens()[2];
  if (kind == "box") {
    o->kind = ObjectKind::kBox;
  } else if (kind == "panel") {
    o->kind = ObjectKind::kPanel;
  } else {
    return p.fail("KIND: '" + kind + "' is neither 'box' nor 'panel'");
  }
  long long features = 0, seed = 0;
  if (!p.number_in(3, "X_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &o->x_mm) ||
      !p.number_in(4, "Y_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &o->y_mm) ||
      !p.number_in(5, "BASE_Z_MM", 0.0, kMaxWorldSizeMm, &o->base_z_mm) ||
      !p.angle_deg(6, "YAW_DEG", &o->yaw_rad) || !p.positive(7, "WIDTH_MM", kMaxWorldSizeMm, &o->width_mm) ||
      !p.positive(8, "DEPTH_MM", kMaxWorldSizeMm, &o->depth_mm) ||
      !p.positive(9, "HEIGHT_MM", kMaxWorldSizeMm, &o->height_mm) ||
      !p.integer(10, "FEATURES", 1, static_cast<long long>(algo::kMaxFeaturesPerObject), &features) ||
      !p.integer(11, "SEED", 0, 4294967295ll, &seed)) {
    return false;
  }
  o->feature_count = static_cast<int>(features);
  o->appearance_seed = static_cast<std::uint32_t>(seed);
  o->present = !absent;
  o->source_line = p.line();
  return true;
}

bool same_appearance(const ObjectSpec& a, const ObjectSpec& b) {
  return a.kind == b.kind && a.width_mm == b.width_mm && a.depth_mm == b.depth_mm &&
         a.height_mm == b.height_mm && a.feature_count == b.feature_count &&
         a.appearance_seed == b.appearance_seed && a.texture == b.texture;
}

struct Seen {
  bool world = false, camera = false, clutter = false, textures = false;
};

bool parse_line(LineParser& p, World* w, Seen* seen) {
  const std::vector<std::string>& t = p.tokens();
  const std::string& rec = t[0];
  if (rec == "world") {
    if (seen->world) return p.fail("second 'world' record");
    if (!need_count(p, 3, "NAME WIDTH_MM HEIGHT_MM")) return false;
    w->name = t[1];
    if (!p.positive(2, "WIDTH_MM", kMaxWorldSizeMm, &w->width_mm) ||
        !p.positive(3, "HEIGHT_MM", kMaxWorldSizeMm, &w->height_mm)) {
      return false;
    }
    seen->world = true;
    return true;
  }
  if (rec == "clutter_seed") {
    if (seen->clutter) return p.fail("second 'clutter_seed' record");
    if (!need_count(p, 1, "SEED")) return false;
    long long seed = 0;
    if (!p.integer(1, "SEED", 0, 4294967295ll, &seed)) return false;
    w->clutter_seed = static_cast<std::uint32_t>(seed);
    seen->clutter = true;
    return true;
  }
  if (rec == "textures") {
    if (seen->textures) return p.fail("second 'textures' record");
    if (!need_count(p, 1, "DIR")) return false;
    w->textures_dir = t[1];
    seen->textures = true;
    return true;
  }
  if (rec == "camera") {
    if (seen->camera) return p.fail("second 'camera' record");
    seen->camera = true;
    return parse_camera(p, &w->camera);
  }
  if (rec == "laser") {
    LaserSpec l;
    if (!parse_laser(p, &l)) return false;
    double beams = laser_beams(l);
    for (const LaserSpec& other : w->lasers) beams += laser_beams(other);
    if (beams > static_cast<double>(kMaxBeams)) {
      return p.fail("laser: " + LineParser::fmt(laser_beams(l)) + " beams (FOV_DEG / STEP_DEG + 1), " +
                    LineParser::fmt(beams) + " over all lasers; the localizer's scan holds at most " +
                    std::to_string(kMaxBeams) + " points (algo::kMaxScanPoints)");
    }
    w->lasers.push_back(l);
    return true;
  }
  if (rec == "obstacle") {
    if (t.size() < 3) return p.fail("'obstacle' needs NAME HEIGHT_MM and at least 3 vertices");
    Obstacle o;
    o.name = t[1];
    if (!p.positive(2, "HEIGHT_MM", kMaxWorldSizeMm, &o.height_mm) || !p.polygon(3, &o.shape)) return false;
    w->obstacles.push_back(o);
    return true;
  }
  if (rec == "object") {
    ObjectSpec o;
    if (!parse_object(p, &o)) return false;
    for (const ObjectSpec& other : w->objects) {
      if (other.label == o.label && !same_appearance(other, o)) {
        return p.fail("label '" + o.label + "' is already used by an object of another appearance");
      }
      if (!o.texture.empty() && other.texture == o.texture && other.label != o.label) {
        return p.fail("texture '" + o.texture + "' is already painted on object '" + other.label +
                      "': objects that share a picture must share a label");
      }
    }
    w->objects.push_back(o);
    return true;
  }
  if (rec == "node") {
    if (t.size() < 6 || t[5] != "region") {
      return p.fail("'node' needs NAME X_MM Y_MM THETA_DEG region X1 Y1 X2 Y2 X3 Y3 ...");
    }
    if (w->nodes.size() >= kMaxNodes) {
      return p.fail("node '" + t[1] + "': the localizer's map holds at most " + std::to_string(kMaxNodes) +
                    " nodes (algo::kMaxNodes)");
    }
    NodeSpec n;
    if (!p.label(1, "NAME", &n.name)) return false;
    for (const NodeSpec& other : w->nodes) {
      if (other.name == n.name) return p.fail("node name '" + n.name + "' is used twice");
    }
    if (!p.number_in(2, "X_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &n.pose.x_mm) ||
        !p.number_in(3, "Y_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &n.pose.y_mm) ||
        !p.angle_deg(4, "THETA_DEG", &n.pose.theta_rad) || !p.polygon(6, &n.region)) {
      return false;
    }
    if (n.region.vertices_mm.size() > kMaxRegionVertices) {
      return p.fail("node '" + n.name + "': region has " + std::to_string(n.region.vertices_mm.size()) +
                    " vertices; the localizer holds at most " + std::to_string(kMaxRegionVertices) +
                    " (algo::kMaxRegionVertices)");
    }
    w->nodes.push_back(n);
    return true;
  }
  if (rec == "person") {
    const std::size_t got = t.size() - 1;
    if (got != 3 && got != 4) {
      return p.fail("'person' needs 3 or 4 values (X_MM Y_MM RADIUS_MM [HEIGHT_MM]), got " +
                    std::to_string(got));
    }
    PersonSpec s;
    if (!p.number_in(1, "X_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &s.x_mm) ||
        !p.number_in(2, "Y_MM", -kMaxCoordinateMm, kMaxCoordinateMm, &s.y_mm) ||
        !p.positive(3, "RADIUS_MM", kMaxWorldSizeMm, &s.radius_mm) ||
        (got == 4 && !p.positive(4, "HEIGHT_MM", kMaxWorldSizeMm, &s.height_mm))) {
      return false;
    }
    w->people.push_back(s);
    return true;
  }
  return p.fail("unknown record '" + rec + "'");
}

// Shortest decimal text that reads back as exactly v (up to 17 digits).
std::string fmt_exact(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// Degrees whose conversion back with deg_to_rad gives exactly rad when possible.
std::string fmt_angle_deg(double rad) {
  const double deg = algo::rad_to_deg(rad);
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, deg);
    if (algo::deg_to_rad(std::strtod(buf, nullptr)) == rad) return buf;
  }
  return fmt_exact(deg);
}

void append_polygon(std::ostringstream& os, const Polygon& poly) {
  for (const Vec2& v : poly.vertices_mm) os << ' ' << fmt_exact(v.x_mm) << ' ' << fmt_exact(v.y_mm);
}

}  // namespace

bool parse_world(const std::string& text, const std::string& source_name, World* out, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  err.clear();
  if (out == nullptr) {
    err = source_name + ": no output world given";
    return false;
  }
  World w;
  w.source_name = source_name;
  Seen seen;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = source_name + ":" + std::to_string(line_no) + ": ";
    for (std::size_t i = 0; i < line.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(line[i]);
      if ((c < 0x20 && c != '\t' && c != '\r' && c != '\v' && c != '\f') || c == 0x7f) {
        char buf[80];
        std::snprintf(buf, sizeof buf, "byte 0x%02x at column %zu is not text", c, i + 1);
        err = where + buf;
        return false;
      }
    }
    std::vector<std::string> tokens = split_tokens(line);
    if (tokens.empty()) continue;
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      if (tokens[i].size() > kMaxTokenBytes) {
        err = where + "field " + std::to_string(i + 1) + " is " + std::to_string(tokens[i].size()) +
              " bytes long; a field is at most " + std::to_string(kMaxTokenBytes) + " bytes";
        return false;
      }
    }
    LineParser p(source_name, line_no, std::move(tokens));
    if (!parse_line(p, &w, &seen)) {
      err = p.error();
      return false;
    }
  }
  if (!seen.world) {
    err = source_name + ":" + std::to_string(line_no) + ": end of file without a 'world' record";
    return false;
  }
  *out = std::move(w);
  return true;
}

bool load_world(const std::string& path, World* out, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    err = path + ": cannot open file: " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    err = path + (S_ISDIR(st.st_mode) ? ": is a directory, not a world file" : ": cannot read file");
    ::close(fd);
    return false;
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = path + ": cannot read file: " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > kMaxFileBytes) {
      err = path + ": longer than " + std::to_string(kMaxFileBytes / (1024 * 1024)) +
            " MiB, the most a world file may hold";
      ::close(fd);
      return false;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return parse_world(text, path, out, error);
}

std::string format_world(const World& w) {
  std::ostringstream os;
  const CameraSpec& c = w.camera;
  os << "# hybridloc world file (format: docs/world-format.md). Units: mm, degrees.\n";
  os << "world " << w.name << ' ' << fmt_exact(w.width_mm) << ' ' << fmt_exact(w.height_mm) << '\n';
  os << "clutter_seed " << w.clutter_seed << '\n';
  os << "camera directions=" << c.directions << " hfov_deg=" << fmt_exact(c.hfov_deg)
     << " vfov_deg=" << fmt_exact(c.vfov_deg) << " height_mm=" << fmt_exact(c.height_mm)
     << " max_range_mm=" << fmt_exact(c.max_range_mm)
     << " max_incidence_deg=" << fmt_exact(c.max_incidence_deg)
     << " detection_probability=" << fmt_exact(c.detection_probability)
     << " descriptor_noise=" << fmt_exact(c.descriptor_noise) << " focal_px=" << fmt_exact(c.focal_px)
     << " baseline_mm=" << fmt_exact(c.baseline_mm)
     << " disparity_noise_px=" << fmt_exact(c.disparity_noise_px)
     << " pixel_noise_px=" << fmt_exact(c.pixel_noise_px) << " clutter_per_m=" << fmt_exact(c.clutter_per_m)
     << " image_width_px=" << c.image_width_px << " image_height_px=" << c.image_height_px
     << " cx_px=" << fmt_exact(c.cx_px) << " cy_px=" << fmt_exact(c.cy_px)
     << " gray_noise_sigma=" << fmt_exact(c.gray_noise_sigma) << '\n';
  if (!w.textures_dir.empty()) os << "textures " << w.textures_dir << '\n';
  os << "# laser X_MM Y_MM THETA_DEG HEIGHT_MM FOV_DEG STEP_DEG MAX_RANGE_MM NOISE_SIGMA_MM SPURIOUS\n";
  for (const LaserSpec& l : w.lasers) {
    os << "laser " << fmt_exact(l.mount.x_mm) << ' ' << fmt_exact(l.mount.y_mm) << ' '
       << fmt_angle_deg(l.mount.theta_rad) << ' ' << fmt_exact(l.height_mm) << ' ' << fmt_exact(l.fov_deg)
       << ' ' << fmt_exact(l.step_deg) << ' ' << fmt_exact(l.max_range_mm) << ' '
       << fmt_exact(l.noise_sigma_mm) << ' ' << fmt_exact(l.spurious_rate) << '\n';
  }
  os << "# obstacle NAME HEIGHT_MM X1 Y1 X2 Y2 X3 Y3 ...\n";
  for (const Obstacle& o : w.obstacles) {
    os << "obstacle " << o.name << ' ' << fmt_exact(o.height_mm);
    append_polygon(os, o.shape);
    os << '\n';
  }
  os << "# object LABEL KIND X_MM Y_MM BASE_Z_MM YAW_DEG WIDTH_MM DEPTH_MM HEIGHT_MM FEATURES SEED "
        "[texture=FILE] [absent]\n";
  for (const ObjectSpec& o : w.objects) {
    os << "object " << o.label << ' ' << (o.kind == ObjectKind::kBox ? "box" : "panel") << ' '
       << fmt_exact(o.x_mm) << ' ' << fmt_exact(o.y_mm) << ' ' << fmt_exact(o.base_z_mm) << ' '
       << fmt_angle_deg(o.yaw_rad) << ' ' << fmt_exact(o.width_mm) << ' ' << fmt_exact(o.depth_mm) << ' '
       << fmt_exact(o.height_mm) << ' ' << o.feature_count << ' ' << o.appearance_seed
       << (o.texture.empty() ? "" : " texture=" + o.texture) << (o.present ? "" : " absent") << '\n';
  }
  os << "# node NAME X_MM Y_MM THETA_DEG region X1 Y1 X2 Y2 X3 Y3 ...\n";
  for (const NodeSpec& n : w.nodes) {
    os << "node " << n.name << ' ' << fmt_exact(n.pose.x_mm) << ' ' << fmt_exact(n.pose.y_mm) << ' '
       << fmt_angle_deg(n.pose.theta_rad) << " region";
    append_polygon(os, n.region);
    os << '\n';
  }
  if (!w.people.empty()) os << "# person X_MM Y_MM RADIUS_MM HEIGHT_MM\n";
  for (const PersonSpec& s : w.people) {
    os << "person " << fmt_exact(s.x_mm) << ' ' << fmt_exact(s.y_mm) << ' ' << fmt_exact(s.radius_mm) << ' '
       << fmt_exact(s.height_mm) << '\n';
  }
  return os.str();
}

}  // namespace hybridloc::sim
