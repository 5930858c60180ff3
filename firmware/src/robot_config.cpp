// parse_robot_config: a table of keys, each with its type, range and place in RobotConfig.
#include "hybridloc/firmware/robot_config.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace hybridloc::firmware {
namespace {

enum class Kind : std::uint8_t { kPath, kNode, kDouble, kU32, kMount, kDirections };

struct Key {
  const char* name;
  Kind kind;
  double min;
  double max;
  std::size_t offset;
};

#define HL_KEY(field, kind, lo, hi)                    \
  Key {                                                \
#field, kind, lo, hi, offsetof(RobotConfig, field) \
  }

const Key kKeys[] = {
    HL_KEY(can_interface, Kind::kPath, 0, 0),
    HL_KEY(pan_node, Kind::kNode, 1, 127),
    HL_KEY(tilt_node, Kind::kNode, 1, 127),
    HL_KEY(pan_counts_per_rad, Kind::kDouble, -1e9, 1e9),
    HL_KEY(tilt_counts_per_rad, Kind::kDouble, -1e9, 1e9),
    HL_KEY(pan_min_deg, Kind::kDouble, -360, 360),
    HL_KEY(pan_max_deg, Kind::kDouble, -360, 360),
    HL_KEY(tilt_min_deg, Kind::kDouble, -90, 90),
    HL_KEY(tilt_max_deg, Kind::kDouble, -90, 90),
    HL_KEY(laser_front, Kind::kPath, 0, 0),
    HL_KEY(laser_back, Kind::kPath, 0, 0),
    HL_KEY(laser_baud, Kind::kU32, 9600, 500000),
    HL_KEY(laser_front_mount, Kind::kMount, -5000, 5000),
    HL_KEY(laser_back_mount, Kind::kMount, -5000, 5000),
    HL_KEY(camera, Kind::kPath, 0, 0),
    HL_KEY(camera_width_px, Kind::kU32, 2, 4096),
    HL_KEY(camera_height_px, Kind::kU32, 1, 4096),
    HL_KEY(calibration, Kind::kPath, 0, 0),
    HL_KEY(camera_height_mm, Kind::kDouble, 0, 5000),
    HL_KEY(directions, Kind::kDirections, 1, 16),
    HL_KEY(tilt_deg, Kind::kDouble, -90, 90),
};
constexpr std::size_t kKeyCount = sizeof kKeys / sizeof kKeys[0];

#undef HL_KEY

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

// A whole decimal number token (no hex, no inf/nan, no trailing bytes).
bool parse_double(const char* s, double* v) {
  if (*s == '\0') return false;
  for (const char* p = s; *p != '\0'; ++p) {
    const char c = *p;
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')) return false;
  }
  char* end = nullptr;
  const double x = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(x)) return false;
  *v = x;
  return true;
}

Status fail(ConfigError* e, const char* reason, std::uint32_t line) {
  if (e != nullptr) {
    e->reason = reason;
    e->line = line;
  }
  return Status::kParseError;
}

// Splits `value` at white space into at most `max` zero-terminated tokens (in place).
std::size_t tokens(char* value, char** out, std::size_t max) {
  std::size_t n = 0;
  char* p = value;
  while (*p != '\0') {
    while (is_space(*p)) *p++ = '\0';
    if (*p == '\0') break;
    if (n == max) return max + 1;
    out[n++] = p;
    while (*p != '\0' && !is_space(*p)) ++p;
  }
  return n;
}

Status set_value(const Key& k, char* value, RobotConfig* cfg, ConfigError* e, std::uint32_t line) {
  char* base = reinterpret_cast<char*>(cfg) + k.offset;
  char* tok[4];
  const std::size_t n = tokens(value, tok, 3);
  if (k.kind == Kind::kPath) {
    if (n != 1) return fail(e, "a path is one token", line);
    const std::size_t len = std::strlen(tok[0]);
    if (len >= kConfigPathCapacity) {
      if (e != nullptr) {
        e->reason = "path longer than kConfigPathCapacity";
        e->line = line;
      }
      return Status::kCapacityExceeded;
    }
    std::memcpy(base, tok[0], len + 1);
    return Status::kOk;
  }
  if (k.kind == Kind::kMount) {
    double v[3];
    if (n != 3 || !parse_double(tok[0], &v[0]) || !parse_double(tok[1], &v[1]) ||
        !parse_double(tok[2], &v[2])) {
      return fail(e, "a mount is three numbers: x_mm y_mm theta_deg", line);
    }
    if (std::fabs(v[0]) > k.max || std::fabs(v[1]) > k.max || std::fabs(v[2]) > 360.0) {
      return fail(e, "mount out of range (|x|, |y| <= 5000 mm, |theta| <= 360 deg)", line);
    }
    MountPose* m = reinterpret_cast<MountPose*>(base);
    *m = MountPose{v[0], v[1], v[2]};
    return Status::kOk;
  }
  double v = 0.0;
  if (n != 1 || !parse_double(tok[0], &v)) return fail(e, "not a number", line);
  if (v < k.min || v > k.max) return fail(e, "value out of range", line);
  switch (k.kind) {
    case Kind::kDouble:
      *reinterpret_cast<double*>(base) = v;
      break;
    case Kind::kNode:
    case Kind::kDirections:
      if (v != std::floor(v)) return fail(e, "not a whole number", line);
      *reinterpret_cast<std::uint8_t*>(base) = static_cast<std::uint8_t>(v);
      break;
    case Kind::kU32:
      if (v != std::floor(v)) return fail(e, "not a whole number", line);
      *reinterpret_cast<std::uint32_t*>(base) = static_cast<std::uint32_t>(v);
      break;
    default:
      break;
  }
  return Status::kOk;
}

}  // namespace

Status parse_robot_config(Span<const char> text, RobotConfig* out, ConfigError* error) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (text.size() > kConfigMaxBytes) {
    if (error != nullptr) *error = ConfigError{"configuration file over kConfigMaxBytes", 0};
    return Status::kCapacityExceeded;
  }
  RobotConfig cfg;
  bool seen[kKeyCount] = {};
  std::uint32_t line_no = 0;
  std::size_t pos = 0;
  char line[512];
  while (pos < text.size()) {
    ++line_no;
    std::size_t end = pos;
    while (end < text.size() && text[end] != '\n') ++end;
    const std::size_t len = end - pos;
    if (len >= sizeof line) return fail(error, "line too long", line_no);
    std::memcpy(line, text.data() + pos, len);
    line[len] = '\0';
    pos = end < text.size() ? end + 1 : end;
    if (std::memchr(line, '\0', len) != nullptr) return fail(error, "NUL byte in the line", line_no);
    char* hash = std::strchr(line, '#');
    if (hash != nullptr) *hash = '\0';
    char* p = line;
    while (is_space(*p)) ++p;
    if (*p == '\0') continue;
    char* eq = std::strchr(p, '=');
    if (eq == nullptr) return fail(error, "expected key = value", line_no);
    *eq = '\0';
    char* key_end = eq;
    while (key_end > p && is_space(key_end[-1])) *--key_end = '\0';
    std::size_t k = 0;
    while (k < kKeyCount && std::strcmp(kKeys[k].name, p) != 0) ++k;
    if (k == kKeyCount) return fail(error, "unknown key", line_no);
    if (seen[k]) return fail(error, "key given twice", line_no);
    seen[k] = true;
    HL_TRY(set_value(kKeys[k], eq + 1, &cfg, error, line_no));
  }
  if (cfg.pan_min_deg >= cfg.pan_max_deg || cfg.tilt_min_deg >= cfg.tilt_max_deg) {
    return fail(error, "a minimum angle is not below its maximum", 0);
  }
  if (cfg.pan_node == cfg.tilt_node) return fail(error, "pan_node and tilt_node are the same", 0);
  if (cfg.pan_counts_per_rad == 0.0 || cfg.tilt_counts_per_rad == 0.0) {
    return fail(error, "counts_per_rad must not be 0", 0);
  }
  if (cfg.camera_width_px % 2 != 0) return fail(error, "camera_width_px must be even (two eyes)", 0);
  *out = cfg;
  return Status::kOk;
}

}  // namespace hybridloc::firmware
