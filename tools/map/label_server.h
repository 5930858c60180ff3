// `hybridloc-map label RECORDING --labels labels.json [--listen HOST:PORT] [--page-dir DIR]`: the
// labelling page (docs/labelling.md). A local web server (cpp-httplib) for the page in
// tools/map/label_page/ and its JSON API over one recording and one labels file:
//   GET  /, /label.js, /label.css           the page (nothing else is served)
//   GET  /api/recording                     nodes, views (pan/tilt), features (u, v, label), limits
//   GET  /api/image?node=N&view=V[&thumb=1] the view's left image as PNG
//   GET  /api/labels                        {"revision", "labels"} or {"revision", "error"}
//   POST /api/labels {"revision", "labels"} save (409 when the revision is stale)
//   POST /api/map {"labels"}                the map these labels would build
// Every request needs the token (query `token` or header X-Hybridloc-Token) and a Host header naming
// the listening address (127.0.0.1:PORT or localhost:PORT): 403 otherwise. Host program: allocates.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::tools {

inline constexpr std::size_t kLabelMaxBodyBytes = std::size_t{4} << 20;  // a save or map request
inline constexpr int kLabelTokenBytes = 16;                              // 128 bits

// What the server holds: the recording (read once), the labels file and its revision.
struct LabelState {
  std::string recording_path;
  std::string labels_path;
  mapping::McapTopicNames topics;  // the bag's topic names (options of the command)
  mapping::Recording recording;
  std::string labels_json;  // the file's text as loaded or last saved ("" when there is none)
  std::string load_error;   // the file did not parse: why (the page shows it)
  std::uint64_t revision = 0;
  int min_features = 11;  // the recognizer's minimum (RecordingMapOptions::landmark_min_features)
  std::map<std::string, std::string> png_cache;  // the views' images served so far
  std::mutex mutex;
};

// An HTTP answer of the API: status and JSON body.
struct LabelReply {
  int status = 200;
  std::string body;
};

int label_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err);

// The API, without HTTP (label_api.cpp).
std::string label_recording_json(const LabelState& state);
LabelReply label_get_labels(LabelState* state);
LabelReply label_save(LabelState* state, const std::string& body);
LabelReply label_build_map(LabelState* state, const std::string& body);
// {"error": message} (escaped).
std::string label_error_json(const std::string& message);
// Loads state->labels_path into labels_json / load_error (a missing file: no labels, no error).
void label_load_file(LabelState* state);
// Writes text to path atomically: PATH.tmp, fsync, the old file renamed to PATH.bak, rename.
bool write_file_atomic(const std::string& path, const std::string& text, std::string* error);
// A mono8 image as PNG (every `step`-th pixel: a thumbnail).
bool encode_png_mono8(int width, int height, const std::vector<std::uint8_t>& pixels, int step,
                      std::string* png);

// The server (label_http.cpp): serves until SIGINT / SIGTERM. Prints the URL first on out.
int run_label_server(LabelState* state, const std::string& host, int port, const std::string& page_dir,
                     std::FILE* out, std::FILE* err);

}  // namespace hybridloc::tools
