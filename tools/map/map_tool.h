// hybridloc-map, the mapper's tool for map images (docs/map-image.md), behind one
// entry point (main.cpp is a thin wrapper; the parts live in map_*.cpp):
//   hybridloc-map build (--world FILE | --builtin home) --out FILE [--seed N]
//   hybridloc-map check FILE
//   hybridloc-map info FILE [--json]
//   hybridloc-map draw FILE --svg OUT
//   hybridloc-map export-grid FILE --out PREFIX [--resolution M]
// Host program: the standard library is allowed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"

namespace hybridloc::tools {

enum MapExit : int {
  kMapOk = 0,
  kMapUsage = 1,       // bad command line
  kMapFileError = 2,   // a file cannot be read or written, a world file does not parse
  kMapInvalidMap = 3,  // the map image is refused (the reason is printed) or the map cannot be built
};

int run_map_tool(int argc, char** argv, std::FILE* out, std::FILE* err);

// A loaded image: its bytes, what the decoder saw, and the decoded map (static storage).
struct LoadedMap {
  std::vector<std::uint8_t> bytes;
  const algo::MapImageInfo* info = nullptr;
  const algo::Map* map = nullptr;
};
// Reads and decodes FILE into the tool's one static Map. Prints the reason to err and
// returns kMapFileError or kMapInvalidMap on failure.
int load_map_file(const std::string& path, LoadedMap* loaded, std::FILE* err);

// The commands (each in its own file).
int build_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err);
int info_command(const LoadedMap& m, const std::string& path, bool json, std::FILE* out);
int draw_command(const LoadedMap& m, const std::string& svg_path, std::FILE* out, std::FILE* err);
int export_grid_command(const LoadedMap& m, const std::string& prefix, double resolution_m, std::FILE* out,
                        std::FILE* err);

// Whole-file I/O; false with a message naming the file and the OS error.
bool read_file_bytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error);
bool write_file_bytes(const std::string& path, const void* data, std::size_t size, std::string* error);

}  // namespace hybridloc::tools
