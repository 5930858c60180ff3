// The labelling page's API without HTTP (label_server.h): the recording as JSON, the labels file
// (load, save atomically with a revision), the map the labels would build, PNG images.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <stb/stb_image_write.h>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/mapping/recording_map.h"
#include "label_server.h"

namespace hybridloc::tools {
namespace {

using nlohmann::json;

algo::Map g_label_map;  // megabytes: static storage, one build at a time
std::mutex g_label_map_mutex;

std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

LabelReply reply(int status, const json& j) {
  return LabelReply{status, dump(j)};
}

LabelReply error_reply(int status, const std::string& message) {
  return reply(status, json{{"error", message}});
}

json point_json(const algo::Point2& p) {
  return json::array({p.x_mm, p.y_mm});
}

// Parses {"labels": {...}} (a body of the page) into labels checked against the recording.
bool labels_from_body(const LabelState& state, const json& body, mapping::Labels* labels,
                      std::string* error) {
  if (!body.is_object() || !body.contains("labels") || !body["labels"].is_object()) {
    *error = "the request has no labels object";
    return false;
  }
  if (!mapping::parse_labels(dump(body["labels"]), labels, error)) return false;
  mapping::Recording copy = state.recording;
  return mapping::apply_labels(*labels, &copy, error);
}

json map_node_json(const algo::Map& map, std::size_t n) {
  const algo::MapNode& node = map.node(n);
  const algo::Pose2& pose = node.pose_in_map;
  json j{
      {"name", node.name.text},
      {"pose", {{"x_mm", pose.x_mm}, {"y_mm", pose.y_mm}, {"theta_deg", algo::rad_to_deg(pose.theta_rad)}}}};
  json region = json::array(), scan = json::array(), objects = json::array();
  for (const algo::Point2& p : node.region_mm) region.push_back(point_json(algo::transform(pose, p)));
  for (const algo::Point2& p : node.scan_mm) scan.push_back(point_json(algo::transform(pose, p)));
  for (std::uint16_t o : node.objects) {
    const algo::MapObject& obj = map.object(o);
    const algo::Point2 c = algo::transform(pose, algo::Point2{obj.centroid_mm.x_mm, obj.centroid_mm.y_mm});
    json jo{{"label", obj.label.text}, {"features", obj.feature_count}, {"centroid_mm", point_json(c)}};
    const int t = map.twin_of(o);
    if (t >= 0) jo["twin_in"] = map.node(map.object(static_cast<std::size_t>(t)).node).name.text;
    objects.push_back(jo);
  }
  j["region_mm"] = region;
  j["scan_mm"] = scan;
  j["objects"] = objects;
  return j;
}

}  // namespace

std::string label_error_json(const std::string& message) {
  return dump(json{{"error", message}});
}

std::string label_recording_json(const LabelState& state) {
  json nodes = json::array();
  for (const mapping::RecordedNode& node : state.recording.nodes) {
    json views = json::array();
    for (std::size_t v = 0; v < node.views.size(); ++v) {
      views.push_back({{"view", v},
                       {"station", node.views[v].station},
                       {"pan_deg", algo::rad_to_deg(node.views[v].pan_rad)},
                       {"tilt_deg", algo::rad_to_deg(node.views[v].tilt_rad)},
                       {"features", json::array()}});
    }
    for (const mapping::RecordedFeature& f : node.features) {
      if (f.view >= views.size() || f.u_px < 0.0f || f.v_px < 0.0f) continue;
      const auto tenth = [](float x) { return std::round(static_cast<double>(x) * 10.0) / 10.0; };
      views[f.view]["features"].push_back(json::array({tenth(f.u_px), tenth(f.v_px), f.label}));
    }
    nodes.push_back({{"name", node.name}, {"views", views}});
  }
  return dump(json{{"source", state.recording.source},
                   {"recording", state.recording_path},
                   {"labels_path", state.labels_path},
                   {"min_features", state.min_features},
                   {"max_label_bytes", mapping::kLabelMaxBytes},
                   {"nodes", nodes}});
}

void label_load_file(LabelState* state) {
  state->labels_json.clear();
  state->load_error.clear();
  std::ifstream in(state->labels_path, std::ios::binary);
  if (!in) return;  // no file yet: no labels
  std::ostringstream text;
  text << in.rdbuf();
  mapping::Labels labels;
  std::string error;
  if (!mapping::parse_labels(text.str(), &labels, &error)) {
    state->load_error = state->labels_path + ": " + error;
    return;
  }
  mapping::Recording copy = state->recording;
  if (!mapping::apply_labels(labels, &copy, &error)) {
    state->load_error = state->labels_path + ": " + error;
    return;
  }
  state->labels_json = mapping::format_labels(labels);
}

LabelReply label_get_labels(LabelState* state) {
  std::lock_guard<std::mutex> lock(state->mutex);
  json j{{"revision", state->revision}, {"path", state->labels_path}};
  if (!state->load_error.empty()) {
    j["error"] = state->load_error;
    j["labels"] = nullptr;
  } else if (state->labels_json.empty()) {
    j["labels"] = json{
        {"format", "hybridloc-labels"}, {"version", mapping::kLabelsFormatVersion}, {"nodes", json::array()}};
  } else {
    j["labels"] = json::parse(state->labels_json, nullptr, false);
  }
  return reply(200, j);
}

LabelReply label_save(LabelState* state, const std::string& body_text) {
  const json body = json::parse(body_text, nullptr, false);
  if (body.is_discarded() || !body.is_object()) return error_reply(400, "the request is not a JSON object");
  if (!body.contains("revision") || !body["revision"].is_number_unsigned()) {
    return error_reply(400, "the request has no revision");
  }
  std::lock_guard<std::mutex> lock(state->mutex);
  const std::uint64_t revision = body["revision"].get<std::uint64_t>();
  if (revision != state->revision) {
    return reply(409,
                 json{{"error", "stale revision " + std::to_string(revision) + ": " + state->labels_path +
                                    " is at revision " + std::to_string(state->revision) +
                                    " (saved from another page); reload to merge"},
                      {"revision", state->revision}});
  }
  mapping::Labels labels;
  std::string error;
  if (!labels_from_body(*state, body, &labels, &error)) return error_reply(400, error);
  const std::string text = mapping::format_labels(labels);
  if (!write_file_atomic(state->labels_path, text, &error)) return error_reply(500, error);
  state->labels_json = text;
  state->load_error.clear();
  ++state->revision;
  return reply(200, json{{"revision", state->revision}, {"path", state->labels_path}});
}

LabelReply label_build_map(LabelState* state, const std::string& body_text) {
  const json body = json::parse(body_text, nullptr, false);
  mapping::Labels labels;
  std::string error;
  if (body.is_discarded() || !labels_from_body(*state, body, &labels, &error)) {
    return error_reply(400, error.empty() ? "the request is not JSON" : error);
  }
  mapping::Recording rec = state->recording;
  if (!mapping::apply_labels(labels, &rec, &error)) return error_reply(400, error);
  std::lock_guard<std::mutex> lock(g_label_map_mutex);
  mapping::RecordingMapOptions options;
  mapping::RecordingMapReport report;
  const Status s = mapping::build_map_from_recording(rec, options, &g_label_map, &report);
  if (s != Status::kOk) {
    return error_reply(422, "the map cannot be built: " +
                                (report.failure.empty() ? std::string(status_message(s)) : report.failure));
  }
  json nodes = json::array(), edges = json::array();
  for (std::size_t n = 0; n < g_label_map.node_count(); ++n) nodes.push_back(map_node_json(g_label_map, n));
  for (const algo::MapEdge& e : g_label_map.edges()) edges.push_back(json::array({e.from, e.to}));
  return reply(200, json{{"nodes", nodes},
                         {"edges", edges},
                         {"objects", g_label_map.object_count()},
                         {"features", g_label_map.features().size()},
                         {"scans", report.scans},
                         {"closures", report.closures}});
}

bool write_file_atomic(const std::string& path, const std::string& text, std::string* error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = tmp + ": cannot create: " + std::strerror(errno);
    return false;
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool ok = done == text.size() && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(tmp.c_str());
    *error = tmp + ": cannot write: " + std::strerror(saved);
    return false;
  }
  // The previous version stays as PATH.bak (a hard link: PATH itself is never missing), then the
  // rename replaces PATH in one step.
  const std::string bak = path + ".bak";
  if (::access(path.c_str(), F_OK) == 0) {
    ::unlink(bak.c_str());
    if (::link(path.c_str(), bak.c_str()) != 0) {
      *error = path + ": cannot keep the backup " + bak + ": " + std::strerror(errno);
      ::unlink(tmp.c_str());
      return false;
    }
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot rename " + tmp + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // the rename itself on disk
    ::close(dfd);
  }
  return true;
}

bool encode_png_mono8(int width, int height, const std::vector<std::uint8_t>& pixels, int step,
                      std::string* png) {
  if (width <= 0 || height <= 0 || step < 1 ||
      pixels.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return false;
  }
  const int w = (width + step - 1) / step, h = (height + step - 1) / step;
  std::vector<std::uint8_t> small(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      small[static_cast<std::size_t>(y) * w + x] =
          pixels[static_cast<std::size_t>(y) * step * width + x * step];
    }
  }
  png->clear();
  auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<std::size_t>(size));
  };
  return stbi_write_png_to_func(sink, png, w, h, 1, small.data(), w) != 0;
}

}  // namespace hybridloc::tools
