// Reading stereo calibration YAML (OpenCV FileStorage, ROS camera_calibration) from a byte span,
// without heap: a scanner for the small YAML subset both write (top-level keys at column 0,
// nested `rows:`, `cols:`, `data: [ ... ]`), then checks of what a rectified pair needs.
#include "hybridloc/hal/stereo_calibration.h"

#include <cmath>
#include <cstring>

namespace hybridloc::hal {
namespace {

// A top-level key's block: from after its ':' to the start of the next top-level line.
struct Block {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::uint32_t line = 0;  // line of the key
};

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

Status fail(CalibParseError* error, Status s, const char* reason, const char* key, std::uint32_t line) {
  if (error != nullptr) {
    error->reason = reason;
    error->key = key;
    error->line = line;
  }
  return s;
}

// 1-based line number of offset `pos`.
std::uint32_t line_of(Span<const char> t, std::size_t pos) {
  std::uint32_t line = 1;
  for (std::size_t i = 0; i < pos && i < t.size(); ++i) {
    if (t[i] == '\n') ++line;
  }
  return line;
}

// True when the text at `pos` is `key` followed by optional spaces and ':' (or ": "); *after is the
// offset after the colon.
bool key_at(Span<const char> t, std::size_t pos, const char* key, std::size_t* after) {
  const std::size_t n = std::strlen(key);
  if (pos + n > t.size() || std::memcmp(t.data() + pos, key, n) != 0) return false;
  std::size_t i = pos + n;
  while (i < t.size() && is_space(t[i])) ++i;
  if (i >= t.size() || t[i] != ':') return false;
  *after = i + 1;
  return true;
}

// Offset of the start of the next line after `pos` (or the end).
std::size_t next_line(Span<const char> t, std::size_t pos) {
  while (pos < t.size() && t[pos] != '\n') ++pos;
  return pos < t.size() ? pos + 1 : pos;
}

// A line that starts a new top-level entry: a non-space, non-comment first character that is not
// a document marker's continuation.
bool starts_top_level(Span<const char> t, std::size_t line_start) {
  if (line_start >= t.size()) return false;
  const char c = t[line_start];
  return !(is_space(c) || c == '\n' || c == '#');
}

bool find_top_key(Span<const char> t, const char* key, Block* out) {
  for (std::size_t pos = 0; pos < t.size(); pos = next_line(t, pos)) {
    std::size_t after = 0;
    if (!key_at(t, pos, key, &after)) continue;
    std::size_t end = next_line(t, pos);
    while (end < t.size() && !starts_top_level(t, end)) end = next_line(t, end);
    out->begin = after;
    out->end = end;
    out->line = line_of(t, pos);
    return true;
  }
  return false;
}

// A nested key inside a block: at the start of a line after indentation, or right after the
// block's own colon / a '{' or ',' (flow style `{rows: 3, cols: 3, data: [...]}`).
bool find_nested_key(Span<const char> t, const Block& b, const char* key, std::size_t* after) {
  for (std::size_t i = b.begin; i < b.end; ++i) {
    const bool at_token_start =
        i == b.begin || t[i - 1] == '\n' || is_space(t[i - 1]) || t[i - 1] == '{' || t[i - 1] == ',';
    if (at_token_start && key_at(t, i, key, after) && *after <= b.end) return true;
  }
  return false;
}

// A decimal number at *pos (spaces skipped). Accepts [+-]digits[.digits][e[+-]digits] and ".5".
bool parse_number(Span<const char> t, std::size_t end, std::size_t* pos, double* value) {
  std::size_t i = *pos;
  while (i < end && (is_space(t[i]) || t[i] == '\n')) ++i;
  bool negative = false;
  if (i < end && (t[i] == '+' || t[i] == '-')) negative = t[i++] == '-';
  std::uint64_t mantissa = 0;
  int exponent10 = 0;
  int digits = 0;
  int significant = 0;
  while (i < end && is_digit(t[i])) {
    if (significant < 19) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(t[i] - '0');
      if (mantissa != 0) ++significant;
    } else {
      ++exponent10;
    }
    ++digits;
    ++i;
  }
  if (i < end && t[i] == '.') {
    ++i;
    while (i < end && is_digit(t[i])) {
      if (significant < 19) {
        mantissa = mantissa * 10 + static_cast<std::uint64_t>(t[i] - '0');
        if (mantissa != 0) ++significant;
        --exponent10;
      }
      ++digits;
      ++i;
    }
  }
  if (digits == 0) return false;
  if (i < end && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < end && (t[i] == '+' || t[i] == '-')) exp_negative = t[i++] == '-';
    int e = 0;
    int exp_digits = 0;
    while (i < end && is_digit(t[i])) {
      if (e < 10000) e = e * 10 + (t[i] - '0');
      ++exp_digits;
      ++i;
    }
    if (exp_digits == 0) return false;
    exponent10 += exp_negative ? -e : e;
  }
  // The token must end here (no "1.2.3", no "12abc").
  if (i < end && !(is_space(t[i]) || t[i] == '\n' || t[i] == ',' || t[i] == ']' || t[i] == '}')) return false;
  if (exponent10 > 308 || exponent10 < -340) return false;
  const double v = static_cast<double>(mantissa) * std::pow(10.0, exponent10);
  if (!std::isfinite(v)) return false;
  *value = negative ? -v : v;
  *pos = i;
  return true;
}

// A whole non-negative integer value of a nested or top-level key.
bool parse_count(Span<const char> t, std::size_t end, std::size_t pos, std::uint32_t* value) {
  double v = 0.0;
  if (!parse_number(t, end, &pos, &v)) return false;
  if (v < 0.0 || v > 100000.0 || v != std::floor(v)) return false;
  *value = static_cast<std::uint32_t>(v);
  return true;
}

// `data: [ a, b, ... ]` inside the block: up to `capacity` values into out, the count in *count.
Status parse_data(Span<const char> t, const Block& b, const char* key, double* out, std::size_t capacity,
                  std::size_t* count, CalibParseError* error) {
  std::size_t pos = 0;
  if (!find_nested_key(t, b, "data", &pos)) {
    return fail(error, Status::kParseError, "matrix without 'data'", key, b.line);
  }
  while (pos < b.end && (is_space(t[pos]) || t[pos] == '\n')) ++pos;
  if (pos >= b.end || t[pos] != '[') {
    return fail(error, Status::kParseError, "'data' is not a [ ] list", key, line_of(t, pos));
  }
  ++pos;
  std::size_t n = 0;
  for (;;) {
    while (pos < b.end && (is_space(t[pos]) || t[pos] == '\n')) ++pos;
    if (pos >= b.end) return fail(error, Status::kParseError, "'data' list has no closing ']'", key, b.line);
    if (t[pos] == ']') break;
    double v = 0.0;
    if (!parse_number(t, b.end, &pos, &v)) {
      return fail(error, Status::kParseError, "not a finite decimal number in 'data'", key, line_of(t, pos));
    }
    if (n >= capacity)
      return fail(error, Status::kParseError, "'data' has more values than the matrix", key, b.line);
    out[n++] = v;
    while (pos < b.end && (is_space(t[pos]) || t[pos] == '\n')) ++pos;
    if (pos < b.end && t[pos] == ',') ++pos;
  }
  *count = n;
  return Status::kOk;
}

// A rows x cols matrix under top-level `key`; rows/cols, when present, must give `expected`.
Status parse_matrix(Span<const char> t, const char* key, double* out, std::size_t expected,
                    CalibParseError* error) {
  Block b;
  if (!find_top_key(t, key, &b)) return fail(error, Status::kParseError, "missing key", key, 0);
  double values[kCalibMaxDistortionCoefficients > 12 ? kCalibMaxDistortionCoefficients : 12];
  std::size_t n = 0;
  HL_TRY(parse_data(t, b, key, values, expected, &n, error));
  std::size_t pos = 0;
  std::uint32_t rows = 0, cols = 0;
  const bool has_rows = find_nested_key(t, b, "rows", &pos) && parse_count(t, b.end, pos, &rows);
  const bool has_cols = find_nested_key(t, b, "cols", &pos) && parse_count(t, b.end, pos, &cols);
  if ((has_rows && has_cols && static_cast<std::size_t>(rows) * cols != expected) || n != expected) {
    return fail(error, Status::kParseError, "matrix of the wrong size", key, b.line);
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = values[i];
  return Status::kOk;
}

// Distortion: 4, 5, 8, 12 or 14 coefficients; beyond k3 they must be zero.
Status parse_distortion(Span<const char> t, const char* key, double* out, CalibParseError* error) {
  Block b;
  if (!find_top_key(t, key, &b)) return fail(error, Status::kParseError, "missing key", key, 0);
  double values[kCalibMaxDistortionCoefficients];
  std::size_t n = 0;
  HL_TRY(parse_data(t, b, key, values, kCalibMaxDistortionCoefficients, &n, error));
  if (!(n == 4 || n == 5 || n == 8 || n == 12 || n == 14)) {
    return fail(error, Status::kParseError, "distortion needs 4, 5, 8, 12 or 14 coefficients", key, b.line);
  }
  for (std::size_t i = kCalibDistortionCoefficients; i < n; ++i) {
    if (values[i] != 0.0) {
      return fail(error, Status::kOutOfRange, "distortion model beyond k1 k2 p1 p2 k3 is not supported", key,
                  b.line);
    }
  }
  for (std::size_t i = 0; i < kCalibDistortionCoefficients; ++i) out[i] = i < n ? values[i] : 0.0;
  return Status::kOk;
}

// An optional top-level whole number (image_width: 640). Absent: *value untouched, kOk.
Status parse_optional_count(Span<const char> t, const char* key, std::uint32_t* value,
                            CalibParseError* error) {
  Block b;
  if (!find_top_key(t, key, &b)) return Status::kOk;
  std::uint32_t v = 0;
  if (!parse_count(t, b.end, b.begin, &v)) {
    return fail(error, Status::kParseError, "not a whole number", key, b.line);
  }
  *value = v;
  return Status::kOk;
}

Status check_text(Span<const char> text, CalibParseError* error) {
  if (text.empty()) return fail(error, Status::kInvalidArgument, "empty calibration text", "", 0);
  if (text.size() > kCalibMaxFileBytes) {
    return fail(error, Status::kCapacityExceeded, "calibration file over kCalibMaxFileBytes", "", 0);
  }
  return Status::kOk;
}

bool finite_all(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool orthonormal(const double* r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double dot = r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] + r[3 * i + 2] * r[3 * j + 2];
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > 1e-6) return false;
    }
  }
  return true;
}

Status check_eye(const EyeCalibration& e, CalibParseError* error) {
  if (!finite_all(e.K, 9) || !finite_all(e.D, kCalibDistortionCoefficients) || !finite_all(e.R, 9) ||
      !finite_all(e.P, 12)) {
    return fail(error, Status::kInvalidArgument, "non-finite calibration value", "", 0);
  }
  if (!(e.K[0] > 0.0 && e.K[4] > 0.0 && e.P[0] > 0.0 && e.P[5] > 0.0)) {
    return fail(error, Status::kInvalidArgument, "focal length not positive", "", 0);
  }
  if (!orthonormal(e.R))
    return fail(error, Status::kInvalidArgument, "rectification matrix not a rotation", "", 0);
  return Status::kOk;
}

}  // namespace

Status parse_opencv_stereo_yaml(Span<const char> text, StereoCalibration* out, CalibParseError* error) {
  if (out == nullptr) return Status::kInvalidArgument;
  HL_TRY(check_text(text, error));
  StereoCalibration c;
  HL_TRY(parse_matrix(text, "M1", c.left.K, 9, error));
  HL_TRY(parse_distortion(text, "D1", c.left.D, error));
  HL_TRY(parse_matrix(text, "M2", c.right.K, 9, error));
  HL_TRY(parse_distortion(text, "D2", c.right.D, error));
  HL_TRY(parse_matrix(text, "R1", c.left.R, 9, error));
  HL_TRY(parse_matrix(text, "R2", c.right.R, 9, error));
  HL_TRY(parse_matrix(text, "P1", c.left.P, 12, error));
  HL_TRY(parse_matrix(text, "P2", c.right.P, 12, error));
  std::uint32_t w = 0, h = 0;
  HL_TRY(parse_optional_count(text, "image_width", &w, error));
  HL_TRY(parse_optional_count(text, "image_height", &h, error));
  c.left.width_px = c.right.width_px = w;
  c.left.height_px = c.right.height_px = h;
  HL_TRY(validate_stereo_calibration(c, error));
  *out = c;
  return Status::kOk;
}

Status parse_ros_camera_yaml(Span<const char> text, EyeCalibration* out, CalibParseError* error) {
  if (out == nullptr) return Status::kInvalidArgument;
  HL_TRY(check_text(text, error));
  EyeCalibration e;
  HL_TRY(parse_optional_count(text, "image_width", &e.width_px, error));
  HL_TRY(parse_optional_count(text, "image_height", &e.height_px, error));
  HL_TRY(parse_matrix(text, "camera_matrix", e.K, 9, error));
  HL_TRY(parse_distortion(text, "distortion_coefficients", e.D, error));
  HL_TRY(parse_matrix(text, "rectification_matrix", e.R, 9, error));
  HL_TRY(parse_matrix(text, "projection_matrix", e.P, 12, error));
  HL_TRY(check_eye(e, error));
  *out = e;
  return Status::kOk;
}

Status validate_stereo_calibration(const StereoCalibration& c, CalibParseError* error) {
  HL_TRY(check_eye(c.left, error));
  HL_TRY(check_eye(c.right, error));
  const double* pl = c.left.P;
  const double* pr = c.right.P;
  const double tol_px = 1e-6 * pl[0];
  if (std::fabs(pl[0] - pr[0]) > tol_px || std::fabs(pl[5] - pr[5]) > tol_px ||
      std::fabs(pl[6] - pr[6]) > 1e-6 * pl[5]) {
    return fail(error, Status::kInvalidArgument, "the eyes' rectified focal lengths or rows differ", "P2", 0);
  }
  if (pl[3] != 0.0 || pl[7] != 0.0 || pr[7] != 0.0) {
    return fail(error, Status::kInvalidArgument,
                "not a horizontal rectified pair (P1 translation or P2 row shift)", "P2", 0);
  }
  if (!(pr[3] < 0.0)) {
    return fail(error, Status::kInvalidArgument,
                "the right eye is not to the right of the left (P2[0][3] >= 0)", "P2", 0);
  }
  if (c.left.width_px != c.right.width_px || c.left.height_px != c.right.height_px) {
    return fail(error, Status::kInvalidArgument, "the eyes have different image sizes", "", 0);
  }
  return Status::kOk;
}

Status rectify_params_for(const EyeCalibration& eye, std::uint32_t width_px, std::uint32_t height_px,
                          RectifyParams* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  RectifyParams p;
  p.camera = PinholeIntrinsics{eye.K[0], eye.K[4], eye.K[2], eye.K[5]};
  p.distortion = RadialTangentialDistortion{eye.D[0], eye.D[1], eye.D[2], eye.D[3], eye.D[4]};
  for (int i = 0; i < 9; ++i) p.R_rect_from_cam[i] = eye.R[i];
  p.rectified = PinholeIntrinsics{eye.P[0], eye.P[5], eye.P[2], eye.P[6]};
  p.width_px = width_px != 0 ? width_px : eye.width_px;
  p.height_px = height_px != 0 ? height_px : eye.height_px;
  if (p.width_px == 0 || p.height_px == 0) return Status::kInvalidArgument;
  if (eye.width_px != 0 && (p.width_px != eye.width_px || p.height_px != eye.height_px)) {
    return Status::kInvalidArgument;  // the camera delivers another size than the one calibrated
  }
  *out = p;
  return Status::kOk;
}

Status rectified_geometry(const StereoCalibration& c, double baseline_scale_to_mm,
                          RectifiedStereoGeometry* out) {
  if (out == nullptr || !(baseline_scale_to_mm > 0.0) || !std::isfinite(baseline_scale_to_mm)) {
    return Status::kInvalidArgument;
  }
  HL_TRY(validate_stereo_calibration(c, nullptr));
  out->focal_px = c.left.P[0];
  out->cx_left_px = c.left.P[2];
  out->cx_right_px = c.right.P[2];
  out->cy_px = c.left.P[6];
  out->baseline_mm = -c.right.P[3] / c.right.P[0] * baseline_scale_to_mm;
  return Status::kOk;
}

}  // namespace hybridloc::hal
