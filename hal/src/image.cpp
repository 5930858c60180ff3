// Pure pixel codecs of the camera: YUYV side-by-side split and pack, PGM header.
#include "hybridloc/hal/image.h"

#include <cstdio>

namespace hybridloc::hal {
namespace {

constexpr std::uint8_t kChromaNeutral = 128;
constexpr std::uint32_t kPgmMaxWidthPx = 2 * kCameraMaxEyeWidthPx;  // a side-by-side file
constexpr std::uint32_t kPgmMaxHeightPx = kCameraMaxEyeHeightPx;

bool is_space(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Reads one header field: skips whitespace and comments, then decimal digits.
struct HeaderCursor {
  Span<const std::uint8_t> bytes;
  std::size_t pos = 0;

  bool skip_space_and_comments() {
    bool skipped = false;
    while (pos < bytes.size()) {
      const std::uint8_t c = bytes[pos];
      if (is_space(c)) {
        ++pos;
        skipped = true;
      } else if (c == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
        skipped = true;
      } else {
        break;
      }
    }
    return skipped;
  }
  // A decimal number of at most 7 digits; false if none.
  bool number(std::uint32_t* value) {
    std::uint32_t v = 0;
    std::size_t digits = 0;
    while (pos < bytes.size() && bytes[pos] >= '0' && bytes[pos] <= '9') {
      if (++digits > 7) return false;
      v = v * 10 + static_cast<std::uint32_t>(bytes[pos] - '0');
      ++pos;
    }
    *value = v;
    return digits > 0;
  }
};

Status fail(const char** message, const char* text) {
  if (message != nullptr) *message = text;
  return Status::kParseError;
}

}  // namespace

Status split_side_by_side_yuyv(Span<const std::uint8_t> yuyv, std::uint32_t width_px, std::uint32_t height_px,
                               std::uint32_t bytes_per_line, StereoFrameRef& frame) {
  if (width_px == 0 || height_px == 0 || width_px % 2 != 0) return Status::kInvalidArgument;
  if (bytes_per_line < 2 * width_px) return Status::kInvalidArgument;
  const std::size_t needed = static_cast<std::size_t>(bytes_per_line) * (height_px - 1) + 2 * width_px;
  if (yuyv.size() < needed) return Status::kProtocolError;
  const std::uint32_t eye_width_px = width_px / 2;
  HL_TRY(frame.set_size(eye_width_px, height_px));
  for (std::uint32_t y = 0; y < height_px; ++y) {
    const std::uint8_t* src = yuyv.data() + static_cast<std::size_t>(y) * bytes_per_line;
    std::uint8_t* left = frame.left().row(y);
    std::uint8_t* right = frame.right().row(y);
    for (std::uint32_t x = 0; x < eye_width_px; ++x) left[x] = src[2 * x];
    const std::uint8_t* src_right = src + 2 * eye_width_px;
    for (std::uint32_t x = 0; x < eye_width_px; ++x) right[x] = src_right[2 * x];
  }
  return Status::kOk;
}

Status split_side_by_side_gray(const GrayImageRef& both, StereoFrameRef& frame) {
  if (both.width_px() == 0 || both.height_px() == 0 || both.width_px() % 2 != 0) {
    return Status::kInvalidArgument;
  }
  const std::uint32_t eye_width_px = both.width_px() / 2;
  HL_TRY(frame.set_size(eye_width_px, both.height_px()));
  for (std::uint32_t y = 0; y < both.height_px(); ++y) {
    const std::uint8_t* src = both.row(y);
    std::uint8_t* left = frame.left().row(y);
    std::uint8_t* right = frame.right().row(y);
    for (std::uint32_t x = 0; x < eye_width_px; ++x) {
      left[x] = src[x];
      right[x] = src[eye_width_px + x];
    }
  }
  return Status::kOk;
}

Status pack_side_by_side_yuyv(const GrayImageRef& left, const GrayImageRef& right,
                              std::uint32_t bytes_per_line, Span<std::uint8_t> out) {
  const std::uint32_t w = left.width_px();
  const std::uint32_t h = left.height_px();
  if (w == 0 || h == 0 || w % 2 != 0 || right.width_px() != w || right.height_px() != h) {
    return Status::kInvalidArgument;
  }
  if (bytes_per_line < 4 * w) return Status::kInvalidArgument;
  if (out.size() < static_cast<std::size_t>(bytes_per_line) * h) return Status::kBufferTooSmall;
  for (std::uint32_t y = 0; y < h; ++y) {
    std::uint8_t* dst = out.data() + static_cast<std::size_t>(y) * bytes_per_line;
    for (std::uint32_t x = 0; x < 2 * w; ++x) {
      dst[2 * x] = x < w ? left.at(x, y) : right.at(x - w, y);
      dst[2 * x + 1] = kChromaNeutral;
    }
    for (std::uint32_t i = 4 * w; i < bytes_per_line; ++i) dst[i] = 0;
  }
  return Status::kOk;
}

Status parse_pgm_header(Span<const std::uint8_t> bytes, PgmHeader* header, const char** message) {
  if (header == nullptr) return Status::kInvalidArgument;
  if (bytes.size() > kPgmMaxHeaderBytes) bytes = bytes.subspan(0, kPgmMaxHeaderBytes);
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5')
    return fail(message, "not a binary PGM (no P5 magic)");
  HeaderCursor cur{bytes, 2};
  std::uint32_t fields[3] = {0, 0, 0};
  const char* const names[3] = {"missing or bad width", "missing or bad height", "missing or bad maxval"};
  for (int i = 0; i < 3; ++i) {
    if (!cur.skip_space_and_comments() || !cur.number(&fields[i])) return fail(message, names[i]);
  }
  if (cur.pos >= bytes.size() || !is_space(bytes[cur.pos])) return fail(message, "header does not end");
  if (fields[0] == 0 || fields[1] == 0 || fields[0] > kPgmMaxWidthPx || fields[1] > kPgmMaxHeightPx) {
    return fail(message, "image size zero or larger than the camera capacity");
  }
  if (fields[2] == 0 || fields[2] > 255)
    return fail(message, "maxval outside 1..255 (16-bit PGM unsupported)");
  header->width_px = fields[0];
  header->height_px = fields[1];
  header->maxval = fields[2];
  header->data_offset = cur.pos + 1;
  if (message != nullptr) *message = "ok";
  return Status::kOk;
}

Status encode_pgm_header(std::uint32_t width_px, std::uint32_t height_px, Span<char> out, std::size_t* size) {
  if (size == nullptr || width_px == 0 || height_px == 0) return Status::kInvalidArgument;
  const int n = std::snprintf(out.data(), out.size(), "P5\n%u %u\n255\n", static_cast<unsigned>(width_px),
                              static_cast<unsigned>(height_px));
  if (n < 0 || static_cast<std::size_t>(n) >= out.size()) return Status::kBufferTooSmall;
  *size = static_cast<std::size_t>(n);
  return Status::kOk;
}

}  // namespace hybridloc::hal
