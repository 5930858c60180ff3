// File I/O of hybridloc-map and loading an image into the tool's static Map.
// Called by map_tool.cpp and map_build.cpp.
#include <cerrno>
#include <cstring>
#include <fstream>

#include "map_tool.h"

namespace hybridloc::tools {
namespace {
algo::Map g_map;                  // megabytes: static storage
algo::MapImageDecoder g_decoder;  // its scratch buffers are tens of kilobytes
}  // namespace

bool read_file_bytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool write_file_bytes(const std::string& path, const void* data, std::size_t size, std::string* error) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    *error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

int load_map_file(const std::string& path, LoadedMap* loaded, std::FILE* err) {
  std::string error;
  if (!read_file_bytes(path, &loaded->bytes, &error)) {
    std::fprintf(err, "hybridloc-map: %s\n", error.c_str());
    return kMapFileError;
  }
  const Status s =
      g_decoder.decode(Span<const std::uint8_t>(loaded->bytes.data(), loaded->bytes.size()), &g_map);
  loaded->info = &g_decoder.info();
  loaded->map = &g_map;
  if (s != Status::kOk) {
    std::fprintf(err, "hybridloc-map: %s: invalid map image: %s (%s)\n", path.c_str(), g_decoder.reason(),
                 status_message(s));
    return kMapInvalidMap;
  }
  return kMapOk;
}

}  // namespace hybridloc::tools
