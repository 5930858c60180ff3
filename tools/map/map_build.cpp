// `hybridloc-map build`: makes a map and writes its image.
// --recording FILE: from a mapper's recording (docs/recording-format.md): an MCAP file (the robot's own
// walk, or a ROS 2 bag: topic names by --scan-topic and the like) or the text recording of
// `hybridloc-sim record`, with the labels of --labels FILE when given (--no-odometry: its scans as if
// recorded without odometry), by the mapping layer's build_map_from_recording (no simulator).
// --world FILE / --builtin home: records the mapper's walk in the simulator first (host_sim's
// build_map). --camera rendered (the default) renders the camera's images and takes PCA-SIFT features
// from them, as the firmware does with its camera; --camera features uses the feature-level camera
// (made-up descriptors).
// Called by map_tool.cpp.
#include <cstdlib>
#include <cstring>

#include <memory>

#include "hybridloc/hal/mcap_writer.h"
#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording_file.h"
#include "hybridloc/mapping/recording_map.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"
#include "map_tool.h"

namespace hybridloc::tools {
namespace {
algo::Map g_built;  // megabytes: static storage

int write_image(const std::string& out_path, std::FILE* err) {
  std::vector<std::uint8_t> image(algo::map_image_bytes(g_built));
  std::size_t written = 0;
  const Status e = algo::encode_map_image(g_built, Span<std::uint8_t>(image.data(), image.size()), &written);
  if (e != Status::kOk) {
    std::fprintf(err, "hybridloc-map build: cannot encode the map: %s\n", status_message(e));
    return kMapInvalidMap;
  }
  std::string error;
  if (!write_file_bytes(out_path, image.data(), written, &error)) {
    std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
    return kMapFileError;
  }
  return kMapOk;
}

// Does the file start with the MCAP magic?
bool is_mcap(const std::vector<std::uint8_t>& head) {
  return head.size() >= hal::kMcapMagicSize &&
         std::memcmp(head.data(), hal::kMcapMagic, hal::kMcapMagicSize) == 0;
}

bool read_head(const std::string& path, std::vector<std::uint8_t>* head) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  head->resize(hal::kMcapMagicSize);
  head->resize(std::fread(head->data(), 1, head->size(), f));
  std::fclose(f);
  return true;
}

int load_any_recording(const std::string& path, const RecordingBuildOptions& ro, mapping::Recording* rec,
                       std::FILE* out, std::FILE* err) {
  std::string error;
  std::vector<std::uint8_t> head;
  if (!check_regular_file(path, "a recording", kMaxMcapFileBytes, &error)) {
    std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
    return kMapFileError;
  }
  if (read_head(path, &head) && is_mcap(head)) {
    mapping::McapReadOptions options;
    options.topics = ro.topics;
    options.odometry = ro.odometry;
    mapping::McapRecordingInfo info;
    if (!mapping::read_mcap_recording(path, options, rec, &info, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    if (!info.complete) {
      std::fprintf(out, "%s: incomplete (%s): %llu messages recovered, %zu nodes, %zu views\n", path.c_str(),
                   info.incomplete_reason.c_str(), static_cast<unsigned long long>(info.messages), info.nodes,
                   info.views);
    }
    if (info.compressed_chunks_skipped > 0) {
      std::fprintf(err,
                   "hybridloc-map build: %s: %zu compressed chunks skipped (compression not supported)\n",
                   path.c_str(), info.compressed_chunks_skipped);
    }
  } else {
    if (ro.topics_given) {
      std::fprintf(err, "hybridloc-map build: the topic options are for MCAP recordings ('%s' is not one)\n",
                   path.c_str());
      return kMapUsage;
    }
    std::vector<std::uint8_t> bytes;
    if (!read_file_bytes(path, "a recording", kMaxRecordingFileBytes, &bytes, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    if (!mapping::parse_recording(std::string(bytes.begin(), bytes.end()), rec, &error)) {
      std::fprintf(err, "hybridloc-map build: %s: %s\n", path.c_str(), error.c_str());
      return kMapFileError;
    }
    if (!ro.odometry) {
      for (mapping::RecordedScan& scan : rec->scans) scan.has_odometry = false;
    }
  }
  if (!ro.labels.empty()) {
    mapping::Labels labels;
    if (!mapping::load_labels(ro.labels, &labels, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    if (!mapping::apply_labels(labels, rec, &error)) {
      std::fprintf(err, "hybridloc-map build: %s: %s\n", ro.labels.c_str(), error.c_str());
      return kMapFileError;
    }
  }
  return kMapOk;
}

int build_from_recording(const std::string& path, const std::string& out_path, std::uint64_t seed,
                         const RecordingBuildOptions& ro, std::FILE* out, std::FILE* err) {
  mapping::Recording rec;
  const int loaded = load_any_recording(path, ro, &rec, out, err);
  if (loaded != kMapOk) return loaded;
  mapping::RecordingMapOptions options;
  options.seed = seed;
  mapping::RecordingMapReport report;
  const Status s = mapping::build_map_from_recording(rec, options, &g_built, &report);
  if (s != Status::kOk) {
    std::fprintf(err, "hybridloc-map build: the map of recording '%s' cannot be built: %s\n", path.c_str(),
                 report.failure.empty() ? status_message(s) : report.failure.c_str());
    return kMapInvalidMap;
  }
  const int w = write_image(out_path, err);
  if (w != kMapOk) return w;
  std::fprintf(
      out,
      "wrote %s: recording '%s', %zu nodes, %zu objects, %zu features, %zu edges, %zu bytes; %zu scans, "
      "%zu of %zu steps matched (%zu without odometry), %zu loop closures, %zu regions computed\n",
      out_path.c_str(), rec.source.c_str(), g_built.node_count(), g_built.object_count(),
      g_built.features().size(), g_built.edges().size(), algo::map_image_bytes(g_built), report.scans,
      report.steps_matched, report.steps_matched + report.steps_odometry, report.steps_blind, report.closures,
      report.computed_regions);
  return kMapOk;
}
}  // namespace

int build_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err) {
  std::string world_path, builtin, recording_path, out_path, camera = "rendered", textures_dir, eigenspace;
  bool camera_given = false;
  sim::MapBuildOptions options;
  RecordingBuildOptions ro;
  bool recording_only = false;  // an option for --recording only was given
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    bool bad_topic = false;
    if (take_topic_option(args, &i, &ro.topics, &bad_topic)) {
      if (bad_topic) {
        std::fprintf(err, "hybridloc-map build: %s needs a topic name (/...)\n", args[i].c_str());
        return kMapUsage;
      }
      ro.topics_given = recording_only = true;
    } else if (args[i] == "--labels" && has_value) {
      ro.labels = args[++i];
      recording_only = true;
    } else if (args[i] == "--no-odometry") {
      ro.odometry = false;
      recording_only = true;
    } else if (args[i] == "--world" && has_value) {
      world_path = args[++i];
    } else if (args[i] == "--builtin" && has_value) {
      builtin = args[++i];
    } else if (args[i] == "--recording" && has_value) {
      recording_path = args[++i];
    } else if (args[i] == "--out" && has_value) {
      out_path = args[++i];
    } else if (args[i] == "--camera" && has_value) {
      camera = args[++i];
      camera_given = true;
      if (camera != "rendered" && camera != "features") {
        std::fprintf(err, "hybridloc-map build: --camera needs rendered or features\n");
        return kMapUsage;
      }
    } else if (args[i] == "--textures" && has_value) {
      textures_dir = args[++i];
    } else if (args[i] == "--eigenspace" && has_value) {
      eigenspace = args[++i];
    } else if (args[i] == "--seed" && has_value) {
      char* end = nullptr;
      const unsigned long long seed = std::strtoull(args[++i].c_str(), &end, 10);
      if (end == nullptr || *end != '\0' || args[i].empty()) {
        std::fprintf(err, "hybridloc-map build: --seed needs a whole number\n");
        return kMapUsage;
      }
      options.seed = seed;
    } else {
      std::fprintf(err, "hybridloc-map build: unexpected argument '%s'\n", args[i].c_str());
      return kMapUsage;
    }
  }
  const int sources =
      (world_path.empty() ? 0 : 1) + (builtin.empty() ? 0 : 1) + (recording_path.empty() ? 0 : 1);
  if (sources != 1 || out_path.empty()) {
    std::fprintf(
        err,
        "hybridloc-map build: needs one of --recording FILE, --world FILE or --builtin home, and --out "
        "FILE\n");
    return kMapUsage;
  }
  if (!recording_path.empty()) {
    if (camera_given || !textures_dir.empty() || !eigenspace.empty()) {
      std::fprintf(
          err,
          "hybridloc-map build: --camera, --textures and --eigenspace are for recording in the simulator; a "
          "recording already holds its features\n");
      return kMapUsage;
    }
    return build_from_recording(recording_path, out_path, options.seed, ro, out, err);
  }
  if (recording_only) {
    std::fprintf(err,
                 "hybridloc-map build: --labels, --no-odometry and the topic options are for --recording\n");
    return kMapUsage;
  }
  sim::World world;
  if (!builtin.empty()) {
    if (builtin != "home") {
      std::fprintf(err, "hybridloc-map build: unknown built-in world '%s' (there is: home)\n",
                   builtin.c_str());
      return kMapUsage;
    }
    world = sim::builtin_home();
  } else {
    std::string error;
    std::vector<std::uint8_t> bytes;
    if (!read_file_bytes(world_path, "a world file", kMaxWorldFileBytes, &bytes, &error) ||
        !sim::parse_world(std::string(bytes.begin(), bytes.end()), world_path, &world, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
  }
  const sim::Simulator simulator(world);
  sim::RenderedRig rig;
  if (camera == "rendered") {
    std::string error;
    if (!eigenspace.empty() &&
        !check_regular_file(eigenspace, "an eigenspace", kMaxEigenspaceFileBytes, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    if (!sim::make_rendered_rig(world, textures_dir, eigenspace, &rig, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    options.rendered = rig.camera.get();
  }
  sim::MapBuildReport report;
  const Status s = sim::build_map(simulator, options, &g_built, &report);
  if (s != Status::kOk) {
    std::fprintf(err, "hybridloc-map build: the map of world '%s' cannot be built: %s\n", world.name.c_str(),
                 report.failure.empty() ? status_message(s) : report.failure.c_str());
    return kMapInvalidMap;
  }
  const int w = write_image(out_path, err);
  if (w != kMapOk) return w;
  std::fprintf(
      out, "wrote %s: world '%s', %s camera, %zu nodes, %zu objects, %zu features, %zu edges, %zu bytes\n",
      out_path.c_str(), world.name.c_str(), camera.c_str(), g_built.node_count(), g_built.object_count(),
      g_built.features().size(), g_built.edges().size(), algo::map_image_bytes(g_built));
  return kMapOk;
}

}  // namespace hybridloc::tools
