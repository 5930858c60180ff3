// Picture files for the host programs: PNG, JPEG, BMP, PGM in; PNG and PGM out. Used for the
// textures of the simulated world, the vision tool's inputs and debug output. Host code only:
// the firmware layers decode nothing (they see GrayImageRef views of pixels).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hybridloc::sim {

// Largest picture side and area accepted from a file (a guard against absurd headers).
inline constexpr int kMaxPictureSidePx = 16384;
inline constexpr std::size_t kMaxPicturePixels = std::size_t{64} * 1024 * 1024;

// An 8-bit gray picture, rows packed (x right, y down, origin top-left).
struct Picture {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> gray;  // width_px * height_px bytes

  bool empty() const { return width_px <= 0 || height_px <= 0; }
  std::uint8_t at(int x_px, int y_px) const {
    return gray[static_cast<std::size_t>(y_px) * static_cast<std::size_t>(width_px) +
                static_cast<std::size_t>(x_px)];
  }
};

// Reads a picture file; colour is converted to gray (ITU-R BT.601 weights). On failure returns
// false with *error = "PATH: reason" (missing, a directory, unreadable, truncated or corrupt,
// zero-size, over the limits above).
bool read_picture(const std::string& path, Picture* out, std::string* error);
// The same from bytes in memory; `name` prefixes the error message.
bool decode_picture(const std::uint8_t* bytes, std::size_t size, const std::string& name, Picture* out,
                    std::string* error);

// Writes an 8-bit gray PNG. False with *error when the picture is empty or the write fails.
bool write_png(const std::string& path, const Picture& picture, std::string* error);

}  // namespace hybridloc::sim
