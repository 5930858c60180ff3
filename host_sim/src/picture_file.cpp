// Picture files through Debian's stb_image / stb_image_write (libstb): decoding and encoding
// only; every check of what comes from the file is ours.
#include "hybridloc/sim/picture_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace hybridloc::sim {
namespace {

bool fail(std::string* error, const std::string& name, const std::string& why) {
  if (error != nullptr) *error = name + ": " + why;
  return false;
}

}  // namespace

bool decode_picture(const std::uint8_t* bytes, std::size_t size, const std::string& name, Picture* out,
                    std::string* error) {
  if (out == nullptr) return fail(error, name, "no output picture");
  *out = Picture();
  if (bytes == nullptr || size == 0) return fail(error, name, "empty file");
  if (size > static_cast<std::size_t>(0x7fffffff)) return fail(error, name, "file larger than 2 GiB");
  const int len = static_cast<int>(size);
  int w = 0, h = 0, channels = 0;
  if (stbi_info_from_memory(bytes, len, &w, &h, &channels) == 0) {
    return fail(error, name, std::string("not a readable picture (") + stbi_failure_reason() + ")");
  }
  if (w <= 0 || h <= 0) return fail(error, name, "zero-size picture");
  if (w > kMaxPictureSidePx || h > kMaxPictureSidePx ||
      static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > kMaxPicturePixels) {
    return fail(error, name,
                "picture of " + std::to_string(w) + " x " + std::to_string(h) + " px is over the limit of " +
                    std::to_string(kMaxPictureSidePx) + " px a side and " +
                    std::to_string(kMaxPicturePixels) + " px");
  }
  unsigned char* pixels = stbi_load_from_memory(bytes, len, &w, &h, &channels, 1);
  if (pixels == nullptr) {
    return fail(error, name, std::string("truncated or corrupt picture (") + stbi_failure_reason() + ")");
  }
  out->width_px = w;
  out->height_px = h;
  out->gray.assign(pixels, pixels + static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  stbi_image_free(pixels);
  return true;
}

bool read_picture(const std::string& path, Picture* out, std::string* error) {
  if (out == nullptr) return fail(error, path, "no output picture");
  *out = Picture();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fail(error, path, std::strerror(errno));
  if (S_ISDIR(st.st_mode)) return fail(error, path, "is a directory, not a picture file");
  if (!S_ISREG(st.st_mode)) return fail(error, path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(error, path, "cannot be opened for reading");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return fail(error, path, "read error");
  return decode_picture(bytes.data(), bytes.size(), path, out, error);
}

bool write_png(const std::string& path, const Picture& picture, std::string* error) {
  if (picture.empty() || picture.gray.size() != static_cast<std::size_t>(picture.width_px) *
                                                    static_cast<std::size_t>(picture.height_px)) {
    return fail(error, path, "empty or inconsistent picture");
  }
  if (stbi_write_png(path.c_str(), picture.width_px, picture.height_px, 1, picture.gray.data(),
                     picture.width_px) == 0) {
    return fail(error, path, "write failed");
  }
  // stb does not report a failed flush on every libc: check that the file is there and not empty.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || st.st_size == 0)
    return fail(error, path, "write failed (file empty)");
  return true;
}

}  // namespace hybridloc::sim
