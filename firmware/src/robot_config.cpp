// parse_robot_config: a table of keys, each with its type, range and place in RobotConfig.
#include "hybridloc/firmware/robot_config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hybridloc/hal/config.h"

namespace hybridloc::firmware {
namespace {

enum class Kind : std::uint8_t { kPath, kNode, kDouble, kU32, kMount, kDirections, kBaud };

struct Key {
  const char* name;
  Kind kind;
  double min;
  double max;
  std::size_t offset;
  const char* range;  // the refusal of a value outside [min, max]: what the device supports
};

// CiA 402 positions are 32-bit: counts_per_rad times the widest pan/tilt limit (360 deg) must fit.
constexpr double kMaxCountsPerRad = 2147483647.0 / (2.0 * 3.14159265358979323846);

#define HL_KEY(field, kind, lo, hi, range)                    \
  Key {                                                       \
#field, kind, lo, hi, offsetof(RobotConfig, field), range \
  }

const Key kKeys[] = {
    HL_KEY(can_interface, Kind::kPath, 0, 0, ""),
    HL_KEY(pan_node, Kind::kNode, 1, 127, "a CANopen node id is 1 to 127"),
    HL_KEY(tilt_node, Kind::kNode, 1, 127, "a CANopen node id is 1 to 127"),
    HL_KEY(pan_counts_per_rad, Kind::kDouble, -kMaxCountsPerRad, kMaxCountsPerRad,
           "over 341782637 counts per radian overflows the drive's 32-bit position at 360 deg"),
    HL_KEY(tilt_counts_per_rad, Kind::kDouble, -kMaxCountsPerRad, kMaxCountsPerRad,
           "over 341782637 counts per radian overflows the drive's 32-bit position at 360 deg"),
    HL_KEY(pan_min_deg, Kind::kDouble, -360, 360, "a pan limit is within -360 .. 360 deg"),
    HL_KEY(pan_max_deg, Kind::kDouble, -360, 360, "a pan limit is within -360 .. 360 deg"),
    HL_KEY(tilt_min_deg, Kind::kDouble, -90, 90, "a tilt limit is within -90 .. 90 deg"),
    HL_KEY(tilt_max_deg, Kind::kDouble, -90, 90, "a tilt limit is within -90 .. 90 deg"),
    HL_KEY(laser_front, Kind::kPath, 0, 0, ""),
    HL_KEY(laser_back, Kind::kPath, 0, 0, ""),
    HL_KEY(laser_baud, Kind::kBaud, 9600, 500000, "the LMS2xx speaks 9600, 19200, 38400 or 500000 baud"),
    HL_KEY(laser_front_mount, Kind::kMount, -5000, 5000, ""),
    HL_KEY(laser_back_mount, Kind::kMount, -5000, 5000, ""),
    HL_KEY(camera, Kind::kPath, 0, 0, ""),
    HL_KEY(camera_width_px, Kind::kU32, 4, 2 * hal::kCameraMaxEyeWidthPx,
           "the side-by-side frame is 4 to 2560 px wide (two eyes of at most 1280 px)"),
    HL_KEY(camera_height_px, Kind::kU32, 1, hal::kCameraMaxEyeHeightPx, "the frame is 1 to 720 px high"),
    HL_KEY(calibration, Kind::kPath, 0, 0, ""),
    HL_KEY(camera_height_mm, Kind::kDouble, 0, 5000, "the camera is 0 to 5000 mm above the floor"),
    HL_KEY(directions, Kind::kDirections, 1, 16, "a sweep has 1 to 16 directions"),
    HL_KEY(tilt_deg, Kind::kDouble, -90, 90, "a tilt is within -90 .. 90 deg"),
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

Status fail(ConfigError* e, const char* reason, std::uint32_t line, Status status = Status::kParseError) {
  if (e != nullptr) {
    e->reason = reason;
    e->line = line;
    if (line == 0) {
      std::snprintf(e->message, sizeof e->message, "%s", reason);
    } else {
      std::snprintf(e->message, sizeof e->message, "line %u: %s", static_cast<unsigned>(line), reason);
    }
  }
  return status;
}

// A value the key does not take: the message names the key and the value as written.
Status fail_value(ConfigError* e, const Key& k, const char* value, const char* reason, std::uint32_t line) {
  (void)fail(e, reason, line);
  if (e != nullptr) {
    std::snprintf(e->message, sizeof e->message, "line %u: %s %.64s: %s", static_cast<unsigned>(line), k.name,
                  value, reason);
  }
  return Status::kParseError;
}

bool is_laser_baud(double v) {
  for (const std::uint32_t b : kLaserBauds) {
    if (v == static_cast<double>(b)) return true;
  }
  return false;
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
    if (len >= kConfigPathCapacity)
      return fail(e, "path longer than kConfigPathCapacity", line, Status::kCapacityExceeded);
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
  if (k.kind == Kind::kBaud ? !is_laser_baud(v) : (v < k.min || v > k.max)) {
    return fail_value(e, k, tok[0], k.range, line);
  }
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
    case Kind::kBaud:
      if (v != std::floor(v)) return fail(e, "not a whole number", line);
      *reinterpret_cast<std::uint32_t*>(base) = static_cast<std::uint32_t>(v);
      break;
    default:
      break;
  }
  return Status::kOk;
}

std::size_t key_index(const char* name) {
  std::size_t k = 0;
  while (k < kKeyCount && std::strcmp(kKeys[k].name, name) != 0) ++k;
  return k;
}

// The keys that must go together, once every line is read; line_of[k]: the line of key k (0: default).
Status check_together(const RobotConfig& cfg, const std::uint32_t* line_of, ConfigError* error) {
  if (cfg.pan_min_deg >= cfg.pan_max_deg || cfg.tilt_min_deg >= cfg.tilt_max_deg) {
    return fail(error, "a minimum angle is not below its maximum", 0);
  }
  if (cfg.pan_node == cfg.tilt_node) return fail(error, "pan_node and tilt_node are the same", 0);
  if (cfg.pan_counts_per_rad == 0.0 || cfg.tilt_counts_per_rad == 0.0) {
    return fail(error, "counts_per_rad must not be 0", 0);
  }
  if (cfg.camera_width_px % 2 != 0) return fail(error, "camera_width_px must be even (two eyes)", 0);
  if (cfg.tilt_deg < cfg.tilt_min_deg || cfg.tilt_deg > cfg.tilt_max_deg) {
    const std::size_t k = key_index("tilt_deg");
    char value[32];
    std::snprintf(value, sizeof value, "%g", cfg.tilt_deg);
    const char* why = "the views' tilt is outside tilt_min_deg .. tilt_max_deg";
    return line_of[k] == 0 ? fail(error, why, 0) : fail_value(error, kKeys[k], value, why, line_of[k]);
  }
  return Status::kOk;
}

// One line (zero-terminated, in place): a comment, a blank, or key = value.
Status read_line(char* line, std::uint32_t line_no, RobotConfig* cfg, std::uint32_t* line_of,
                 ConfigError* error) {
  char* hash = std::strchr(line, '#');
  if (hash != nullptr) *hash = '\0';
  char* p = line;
  while (is_space(*p)) ++p;
  if (*p == '\0') return Status::kOk;
  char* eq = std::strchr(p, '=');
  if (eq == nullptr) return fail(error, "expected key = value", line_no);
  *eq = '\0';
  char* key_end = eq;
  while (key_end > p && is_space(key_end[-1])) *--key_end = '\0';
  const std::size_t k = key_index(p);
  if (k == kKeyCount) return fail(error, "unknown key", line_no);
  if (line_of[k] != 0) return fail(error, "key given twice", line_no);
  line_of[k] = line_no;
  return set_value(kKeys[k], eq + 1, cfg, error, line_no);
}

}  // namespace

Status parse_robot_config(Span<const char> text, RobotConfig* out, ConfigError* error) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (text.size() > kConfigMaxBytes) {
    return fail(error, "configuration file over kConfigMaxBytes", 0, Status::kCapacityExceeded);
  }
  RobotConfig cfg;
  std::uint32_t line_of[kKeyCount] = {};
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
    HL_TRY(read_line(line, line_no, &cfg, line_of, error));
  }
  HL_TRY(check_together(cfg, line_of, error));
  *out = cfg;
  return Status::kOk;
}

}  // namespace hybridloc::firmware
