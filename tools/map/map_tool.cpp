// Command-line dispatch of hybridloc-map and its `check` command (map_tool.h).
// Called by main.cpp.
#include "map_tool.h"

#include <cstdlib>

namespace hybridloc::tools {
namespace {

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: hybridloc-map COMMAND ...\n"
               "  build --recording FILE --out FILE [--seed N] [--labels FILE] [--no-odometry]\n"
               "        [--eigenspace FILE] [--camera-height-mm H]   (a bag without feature messages)\n"
               "        [--scan-topic T] [--odom-topic T] [--features-topic T] [--node-topic T]\n"
               "        [--joints-topic T] [--left-image-topic T] [--right-image-topic T]\n"
               "        [--left-info-topic T] [--right-info-topic T]\n"
               "                         the map of a mapper's recording: an MCAP walk (a ROS 2 bag) or\n"
               "                         the text recording (docs/recording-format.md)\n"
               "  recording info FILE [--json] [topic options]\n"
               "                         an MCAP recording's topics, counts, duration, nodes, views and\n"
               "                         whether it is complete\n"
               "  label RECORDING --labels FILE [--listen HOST:PORT] [topic options]\n"
               "                         the labelling page for an MCAP walk (docs/labelling.md): prints\n"
               "                         its URL with a token, serves until interrupted\n"
               "  build (--world FILE | --builtin home) --out FILE [--seed N]\n"
               "        [--camera rendered|features] [--textures DIR] [--eigenspace FILE]\n"
               "                         record the mapper's walk in the simulator, then its map (default:\n"
               "                         the rendered camera's PCA-SIFT features, as the firmware sees)\n"
               "  check FILE             validate an image (exit 0 when the robot can load it)\n"
               "  info FILE [--json]     nodes with poses, objects, features, sections, bytes\n"
               "  draw FILE --svg OUT    an SVG of the scans, regions, nodes, arcs and objects\n"
               "  export-grid FILE --out PREFIX [--resolution M]\n"
               "                         PREFIX.pgm + PREFIX.yaml, a ROS map_server occupancy grid\n"
               "                         (default 0.05 m per cell)\n"
               "  --help | -h | --version\n"
               "exit codes: 0 ok, 1 usage, 2 file error, 3 invalid map (the reason is printed)\n");
}

int check_command(const LoadedMap& m, const std::string& path, std::FILE* out) {
  const algo::MapImageInfo& i = *m.info;
  std::fprintf(
      out, "%s: ok, format version %u, %u bytes, %u nodes, %u objects, %u features, %u edges, %u sections\n",
      path.c_str(), static_cast<unsigned>(i.format_version), i.file_bytes, i.nodes, i.objects, i.features,
      i.edges, i.section_count);
  return kMapOk;
}

}  // namespace

int run_map_tool(int argc, char** argv, std::FILE* out, std::FILE* err) {
  std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  if (args.empty()) {
    usage(err);
    return kMapUsage;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  // --help or -h anywhere (`hybridloc-map build --help` too): the usage on stdout. (--version: main.cpp.)
  bool help = command == "-h" || command == "--help" || command == "help";
  for (const std::string& a : args) help = help || a == "-h" || a == "--help";
  if (help) {
    usage(out);
    return kMapOk;
  }
  if (command == "build") return build_command(args, out, err);
  if (command == "recording") return recording_command(args, out, err);
  if (command == "label") return label_command(args, out, err);
  if (command != "check" && command != "info" && command != "draw" && command != "export-grid") {
    std::fprintf(err, "hybridloc-map: unknown command '%s'\n", command.c_str());
    usage(err);
    return kMapUsage;
  }
  if (args.empty() || args[0].empty() || args[0][0] == '-') {
    std::fprintf(err, "hybridloc-map %s: needs a map image FILE\n", command.c_str());
    return kMapUsage;
  }
  const std::string path = args[0];
  bool json = false;
  std::string svg_path, prefix;
  double resolution_m = 0.05;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    if (command == "info" && args[i] == "--json") {
      json = true;
    } else if (command == "draw" && args[i] == "--svg" && has_value) {
      svg_path = args[++i];
    } else if (command == "export-grid" && args[i] == "--out" && has_value) {
      prefix = args[++i];
    } else if (command == "export-grid" && args[i] == "--resolution" && has_value) {
      char* end = nullptr;
      resolution_m = std::strtod(args[++i].c_str(), &end);
      if (end == nullptr || *end != '\0' || !(resolution_m >= 0.005 && resolution_m <= 1.0)) {
        std::fprintf(err, "hybridloc-map export-grid: --resolution needs metres per cell in [0.005, 1]\n");
        return kMapUsage;
      }
    } else {
      std::fprintf(err, "hybridloc-map %s: unexpected argument '%s'\n", command.c_str(), args[i].c_str());
      return kMapUsage;
    }
  }
  if (command == "draw" && svg_path.empty()) {
    std::fprintf(err, "hybridloc-map draw: needs --svg OUT\n");
    return kMapUsage;
  }
  if (command == "export-grid" && prefix.empty()) {
    std::fprintf(err, "hybridloc-map export-grid: needs --out PREFIX\n");
    return kMapUsage;
  }
  LoadedMap m;
  const int loaded = load_map_file(path, &m, err);
  if (loaded != kMapOk) return loaded;
  if (command == "check") return check_command(m, path, out);
  if (command == "info") return info_command(m, path, json, out);
  if (command == "draw") return draw_command(m, svg_path, out, err);
  return export_grid_command(m, prefix, resolution_m, out, err);
}

}  // namespace hybridloc::tools
