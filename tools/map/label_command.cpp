// `hybridloc-map label RECORDING --labels FILE [--listen HOST:PORT] [--page-dir DIR]` (label_server.h):
// reads the recording, loads the labels file (a malformed one is reported by the page, not here) and
// serves the page. Called by map_tool.cpp.
#include <cstdlib>

#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording_map.h"
#include "label_server.h"
#include "map_tool.h"

#ifndef HYBRIDLOC_LABEL_PAGE_DIR
#define HYBRIDLOC_LABEL_PAGE_DIR "tools/map/label_page"
#endif

namespace hybridloc::tools {
namespace {

// "HOST:PORT" (PORT 0: any free port).
bool parse_listen(const std::string& text, std::string* host, int* port) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  char* end = nullptr;
  const long p = std::strtol(text.c_str() + colon + 1, &end, 10);
  if (end == nullptr || *end != '\0' || colon + 1 == text.size() || p < 0 || p > 65535) return false;
  *host = text.substr(0, colon);
  *port = static_cast<int>(p);
  return true;
}

}  // namespace

int label_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err) {
  LabelState state;
  std::string host = "127.0.0.1", page_dir = HYBRIDLOC_LABEL_PAGE_DIR;
  int port = 0;
  mapping::McapReadOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    bool bad_topic = false;
    if (take_topic_option(args, &i, &options.topics, &bad_topic)) {
      if (bad_topic) {
        std::fprintf(err, "hybridloc-map label: %s needs a topic name (/...)\n", args[i].c_str());
        return kMapUsage;
      }
    } else if (args[i] == "--labels" && has_value) {
      state.labels_path = args[++i];
    } else if (args[i] == "--listen" && has_value) {
      if (!parse_listen(args[++i], &host, &port)) {
        std::fprintf(err, "hybridloc-map label: --listen needs HOST:PORT (127.0.0.1:8765; port 0: any)\n");
        return kMapUsage;
      }
    } else if (args[i] == "--page-dir" && has_value) {
      page_dir = args[++i];
    } else if (!args[i].empty() && args[i][0] != '-' && state.recording_path.empty()) {
      state.recording_path = args[i];
    } else {
      std::fprintf(err, "hybridloc-map label: unexpected argument '%s'\n", args[i].c_str());
      return kMapUsage;
    }
  }
  if (state.recording_path.empty() || state.labels_path.empty()) {
    std::fprintf(err, "hybridloc-map label: needs RECORDING (an MCAP walk) and --labels FILE\n");
    return kMapUsage;
  }
  std::string error;
  if (!check_regular_file(state.recording_path, "a recording", kMaxMcapFileBytes, &error) ||
      !mapping::read_mcap_recording(state.recording_path, options, &state.recording, nullptr, &error)) {
    std::fprintf(err, "hybridloc-map label: %s\n", error.c_str());
    return kMapFileError;
  }
  state.topics = options.topics;
  state.min_features = mapping::RecordingMapOptions{}.landmark_min_features;
  label_load_file(&state);
  if (!state.load_error.empty()) std::fprintf(err, "hybridloc-map label: %s\n", state.load_error.c_str());
  return run_label_server(&state, host, port, page_dir, out, err);
}

}  // namespace hybridloc::tools
