// hybridloc-map, the mapper's tool for map images (docs/map-image.md), behind one
// entry point (main.cpp is a thin wrapper; the parts live in map_*.cpp):
//   hybridloc-map build (--world FILE | --builtin home) --out FILE [--seed N]
//   hybridloc-map build --recording FILE [--labels FILE] [--no-odometry] [topic options] --out FILE
//   hybridloc-map recording info FILE [--json] [topic options]
//   hybridloc-map label RECORDING --labels FILE [--listen HOST:PORT]   (the labelling page)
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
#include "hybridloc/mapping/mcap_recording.h"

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
int recording_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err);
// `label` (label_server.h; only where cpp-httplib was found, else it says so).
int label_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err);

// `build --recording`'s options (map_build.cpp).
struct RecordingBuildOptions {
  std::string labels;  // a labels file (mapping/labels_file.h); empty: none
  mapping::McapTopicNames topics;
  bool topics_given = false;
  bool odometry = true;  // false: the scans are matched without odometry
  // A bag without feature messages: features from its images with this eigenspace (empty: the
  // repository's) and the stereo head this high above the robot origin.
  std::string eigenspace;
  double camera_height_mm = 0.0;
};
// A topic option (--scan-topic T, ...; map_recording.cpp) at args[*i]: true when it is one (then *i is
// moved past its value; *bad when the value is missing or not a topic name).
bool take_topic_option(const std::vector<std::string>& args, std::size_t* i, mapping::McapTopicNames* topics,
                       bool* bad);
int info_command(const LoadedMap& m, const std::string& path, bool json, std::FILE* out);
int draw_command(const LoadedMap& m, const std::string& svg_path, std::FILE* out, std::FILE* err);
int export_grid_command(const LoadedMap& m, const std::string& prefix, double resolution_m, std::FILE* out,
                        std::FILE* err);

// The most each input may hold: a map image what the firmware's buffer holds (firmware/app/storage.h,
// kMaxMapImageBytes), a world or a recording what their readers take (host_sim, mapping), the PCA-SIFT
// eigenspace a few megabytes (data/pca_sift/eigenspace.bin is 450 KB).
inline constexpr std::size_t kMaxMapFileBytes = std::size_t{8} << 20;
inline constexpr std::size_t kMaxWorldFileBytes = std::size_t{64} << 20;
inline constexpr std::size_t kMaxRecordingFileBytes = std::size_t{1} << 30;
// An MCAP recording is streamed, not read whole: images of a long walk may make tens of gigabytes.
inline constexpr std::size_t kMaxMcapFileBytes = std::size_t{64} << 30;
inline constexpr std::size_t kMaxEigenspaceFileBytes = std::size_t{64} << 20;

// Whole-file input: regular files only (a directory, a FIFO, a device is refused by name, without
// blocking), at most max_bytes (`what` names the kind in the refusal: "a map image"). False with a
// message naming the file and what is wrong.
bool read_file_bytes(const std::string& path, const char* what, std::size_t max_bytes,
                     std::vector<std::uint8_t>* bytes, std::string* error);
// The same checks without reading (a file another library reads itself).
bool check_regular_file(const std::string& path, const char* what, std::size_t max_bytes, std::string* error);
// Output; false with a message naming the file and the OS error.
bool write_file_bytes(const std::string& path, const void* data, std::size_t size, std::string* error);

}  // namespace hybridloc::tools
