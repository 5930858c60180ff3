// `hybridloc-map recording info FILE [--json]`: what `ros2 bag info` prints of an MCAP recording
// (topics with types and counts, duration, start and end, messages) and what the map builder will see
// (nodes, views), whether the file is complete and, when not, why and how many messages were recovered.
// Also the topic-name options shared with `build --recording`. Called by map_tool.cpp and map_build.cpp.
#include <cinttypes>
#include <cstring>

#include <nlohmann/json.hpp>

#include "hybridloc/mapping/mcap_recording.h"
#include "map_tool.h"

namespace hybridloc::tools {
namespace {

struct TopicOption {
  const char* flag;
  std::string mapping::McapTopicNames::*name;
};

const TopicOption kTopicOptions[] = {
    {"--scan-topic", &mapping::McapTopicNames::scan},
    {"--odom-topic", &mapping::McapTopicNames::odom},
    {"--joints-topic", &mapping::McapTopicNames::joints},
    {"--left-image-topic", &mapping::McapTopicNames::left_image},
    {"--right-image-topic", &mapping::McapTopicNames::right_image},
    {"--left-info-topic", &mapping::McapTopicNames::left_info},
    {"--right-info-topic", &mapping::McapTopicNames::right_info},
    {"--features-topic", &mapping::McapTopicNames::features},
    {"--node-topic", &mapping::McapTopicNames::node},
};

// ns since the epoch as "sec.nanosec".
std::string seconds(std::uint64_t ns) {
  char s[48];
  std::snprintf(s, sizeof s, "%" PRIu64 ".%09" PRIu64, static_cast<std::uint64_t>(ns / 1000000000u),
                static_cast<std::uint64_t>(ns % 1000000000u));
  return s;
}

void text_info(const std::string& path, const mapping::McapRecordingInfo& info, std::FILE* out) {
  const std::uint64_t duration = info.end_ns > info.start_ns ? info.end_ns - info.start_ns : 0;
  std::fprintf(out, "Files:             %s\n", path.c_str());
  std::fprintf(out, "Bag size:          %" PRIu64 " bytes\n", info.file_bytes);
  std::fprintf(out, "Storage id:        mcap (profile %s, library %s)\n", info.profile.c_str(),
               info.library.c_str());
  std::fprintf(out, "Duration:          %ss\n", seconds(duration).c_str());
  std::fprintf(out, "Start:             %s\n", seconds(info.start_ns).c_str());
  std::fprintf(out, "End:               %s\n", seconds(info.end_ns).c_str());
  std::fprintf(out, "Messages:          %" PRIu64 "\n", info.messages);
  std::size_t width = 0;
  for (const mapping::McapTopicInfo& t : info.topics) width = t.name.size() > width ? t.name.size() : width;
  for (std::size_t i = 0; i < info.topics.size(); ++i) {
    const mapping::McapTopicInfo& t = info.topics[i];
    std::fprintf(out, "%s Topic: %-*s | Type: %s | Count: %" PRIu64 " | Serialization Format: cdr\n",
                 i == 0 ? "Topic information:" : "                  ", static_cast<int>(width),
                 t.name.c_str(), t.type.c_str(), t.count);
  }
  std::fprintf(out, "Nodes:             %zu\n", info.nodes);
  std::fprintf(out, "Views:             %zu\n", info.views);
  if (info.complete) {
    std::fprintf(out, "Complete:          yes\n");
  } else {
    std::fprintf(
        out, "Complete:          no: %s; %" PRIu64 " messages recovered (%" PRIu64 " of %" PRIu64 " bytes)\n",
        info.incomplete_reason.c_str(), info.messages, info.bytes_read, info.file_bytes);
  }
  if (info.compressed_chunks_skipped > 0) {
    std::fprintf(out, "Skipped:           %zu compressed chunks (not read)\n",
                 info.compressed_chunks_skipped);
  }
}

void json_info(const std::string& path, const mapping::McapRecordingInfo& info, std::FILE* out) {
  nlohmann::json j;
  j["file"] = path;
  j["bytes"] = info.file_bytes;
  j["profile"] = info.profile;
  j["library"] = info.library;
  j["messages"] = info.messages;
  j["start_ns"] = info.start_ns;
  j["end_ns"] = info.end_ns;
  j["duration_s"] = static_cast<double>(info.end_ns > info.start_ns ? info.end_ns - info.start_ns : 0) * 1e-9;
  j["topics"] = nlohmann::json::array();
  for (const mapping::McapTopicInfo& t : info.topics) {
    j["topics"].push_back({{"name", t.name}, {"type", t.type}, {"count", t.count}});
  }
  j["nodes"] = info.nodes;
  j["views"] = info.views;
  j["complete"] = info.complete;
  if (!info.complete) {
    j["incomplete_reason"] = info.incomplete_reason;
    j["messages_recovered"] = info.messages;
    j["bytes_read"] = info.bytes_read;
  }
  j["compressed_chunks_skipped"] = info.compressed_chunks_skipped;
  std::fprintf(out, "%s\n", j.dump().c_str());
}

}  // namespace

bool take_topic_option(const std::vector<std::string>& args, std::size_t* i, mapping::McapTopicNames* topics,
                       bool* bad) {
  for (const TopicOption& o : kTopicOptions) {
    if (args[*i] != o.flag) continue;
    if (*i + 1 >= args.size() || args[*i + 1].empty() || args[*i + 1][0] != '/') {
      *bad = true;
      return true;
    }
    topics->*o.name = args[++*i];
    return true;
  }
  return false;
}

int recording_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err) {
  if (args.empty() || args[0] != "info") {
    std::fprintf(err, "hybridloc-map recording: needs info FILE [--json]\n");
    return kMapUsage;
  }
  std::string path;
  bool json = false;
  mapping::McapTopicNames topics;
  for (std::size_t i = 1; i < args.size(); ++i) {
    bool bad = false;
    if (args[i] == "--json") {
      json = true;
    } else if (take_topic_option(args, &i, &topics, &bad)) {
      if (bad) {
        std::fprintf(err, "hybridloc-map recording info: %s needs a topic name (/...)\n", args[i].c_str());
        return kMapUsage;
      }
    } else if (path.empty() && !args[i].empty() && args[i][0] != '-') {
      path = args[i];
    } else {
      std::fprintf(err, "hybridloc-map recording info: unexpected argument '%s'\n", args[i].c_str());
      return kMapUsage;
    }
  }
  if (path.empty()) {
    std::fprintf(err, "hybridloc-map recording info: needs an MCAP FILE\n");
    return kMapUsage;
  }
  std::string error;
  if (!check_regular_file(path, "an MCAP recording", kMaxMcapFileBytes, &error)) {
    std::fprintf(err, "hybridloc-map recording info: %s\n", error.c_str());
    return kMapFileError;
  }
  mapping::McapRecordingInfo info;
  mapping::McapReadOptions options;
  options.topics = topics;
  mapping::Recording rec;
  if (!mapping::read_mcap_recording(path, options, &rec, &info, &error) &&
      !mapping::read_mcap_info(path, &info, &error)) {
    std::fprintf(err, "hybridloc-map recording info: %s\n", error.c_str());
    return kMapFileError;
  }
  if (json) {
    json_info(path, info, out);
  } else {
    text_info(path, info, out);
  }
  return kMapOk;
}

}  // namespace hybridloc::tools
