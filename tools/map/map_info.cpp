// `hybridloc-map info [--json]`: what an image holds (nodes with their poses in the map
// frame, objects, features, arcs, sections and bytes). Called by map_tool.cpp.
#include <string>

#include "hybridloc/algo/geometry.h"
#include "map_tool.h"

namespace hybridloc::tools {
namespace {

std::string json_string(const char* s) {
  std::string o = "\"";
  for (; *s != '\0'; ++s) {
    const unsigned char c = static_cast<unsigned char>(*s);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c < 0x20 || c >= 0x7F) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      o += esc;
    } else {
      o += static_cast<char>(c);
    }
  }
  return o + "\"";
}

std::string fourcc(std::uint32_t id) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((id >> (8 * i)) & 0xFF);
    s += (c >= 0x20 && c < 0x7F) ? c : '?';
  }
  return s;
}

void text_info(const LoadedMap& m, const std::string& path, std::FILE* out) {
  const algo::Map& map = *m.map;
  const algo::MapImageInfo& info = *m.info;
  std::fprintf(out, "%s: map image format version %u, %u bytes\n", path.c_str(),
               static_cast<unsigned>(info.format_version), info.file_bytes);
  const algo::MapImageCapacities& c = info.built_for;
  std::fprintf(out,
               "built for: descriptor %u, nodes %u, objects %u (%u per node), features %u (%u per object), "
               "edges %u, label %u bytes, region %u vertices, scan %u points\n",
               c.descriptor_dim, c.nodes, c.objects, c.objects_per_node, c.map_features,
               c.features_per_object, c.edges, c.label_bytes, c.region_vertices, c.scan_points);
  std::fprintf(out, "sections:\n");
  for (std::uint32_t i = 0; i < info.section_count; ++i) {
    const algo::MapImageSectionEntry& e = info.sections[i];
    std::fprintf(out, "  %s %-8s offset %8u  %8u bytes  crc32 0x%08X\n", fourcc(e.id).c_str(),
                 algo::map_section_name(e.id), e.offset, e.bytes, e.crc32);
  }
  std::fprintf(out, "%zu nodes (pose of the node frame in the map frame):\n", map.node_count());
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    std::fprintf(
        out, "  %zu %-12s x %9.1f mm  y %9.1f mm  theta %7.2f deg  scan %4zu points  region %2zu vertices\n",
        n, node.name.text, node.pose_in_map.x_mm, node.pose_in_map.y_mm,
        algo::rad_to_deg(node.pose_in_map.theta_rad), node.scan_mm.size(), node.region_mm.size());
    std::fprintf(out, "     objects:");
    for (std::uint16_t o : node.objects) {
      std::fprintf(out, " %s (%u)", map.object(o).label.text,
                   static_cast<unsigned>(map.object(o).feature_count));
      const int t = map.twin_of(o);
      if (t >= 0) {
        std::fprintf(out, " [twin of %s in %s]", map.object(static_cast<std::size_t>(t)).label.text,
                     map.node(map.object(static_cast<std::size_t>(t)).node).name.text);
      }
    }
    std::fprintf(out, "\n");
  }
  std::fprintf(out, "%zu objects, %zu features, %zu edges:\n", map.object_count(), map.features().size(),
               map.edges().size());
  for (const algo::MapEdge& e : map.edges()) {
    std::fprintf(out, "  %s -> %s  x %.1f mm  y %.1f mm  theta %.2f deg\n", map.node(e.from).name.text,
                 map.node(e.to).name.text, e.to_in_from.x_mm, e.to_in_from.y_mm,
                 algo::rad_to_deg(e.to_in_from.theta_rad));
  }
}

void json_info(const LoadedMap& m, const std::string& path, std::FILE* out) {
  const algo::Map& map = *m.map;
  const algo::MapImageInfo& info = *m.info;
  const algo::MapImageCapacities& c = info.built_for;
  std::fprintf(out, "{\n  \"file\": %s,\n  \"bytes\": %u,\n  \"format_version\": %u,\n",
               json_string(path.c_str()).c_str(), info.file_bytes,
               static_cast<unsigned>(info.format_version));
  std::fprintf(
      out,
      "  \"built_for\": {\"descriptor_dim\": %u, \"nodes\": %u, \"objects\": %u, \"objects_per_node\": %u, "
      "\"features_per_object\": %u, \"map_features\": %u, \"edges\": %u, \"label_bytes\": %u, "
      "\"region_vertices\": %u, \"scan_points\": %u},\n",
      c.descriptor_dim, c.nodes, c.objects, c.objects_per_node, c.features_per_object, c.map_features,
      c.edges, c.label_bytes, c.region_vertices, c.scan_points);
  std::fprintf(out, "  \"sections\": [");
  for (std::uint32_t i = 0; i < info.section_count; ++i) {
    const algo::MapImageSectionEntry& e = info.sections[i];
    std::fprintf(
        out, "%s\n    {\"id\": %s, \"name\": \"%s\", \"offset\": %u, \"bytes\": %u, \"crc32\": \"0x%08X\"}",
        i == 0 ? "" : ",", json_string(fourcc(e.id).c_str()).c_str(), algo::map_section_name(e.id), e.offset,
        e.bytes, e.crc32);
  }
  std::fprintf(out,
               "\n  ],\n  \"node_count\": %zu,\n  \"object_count\": %zu,\n  \"feature_count\": %zu,\n"
               "  \"edge_count\": %zu,\n  \"nodes\": [",
               map.node_count(), map.object_count(), map.features().size(), map.edges().size());
  for (std::size_t n = 0; n < map.node_count(); ++n) {
    const algo::MapNode& node = map.node(n);
    std::fprintf(out,
                 "%s\n    {\"index\": %zu, \"name\": %s, \"pose\": {\"x_mm\": %.3f, \"y_mm\": %.3f, "
                 "\"theta_deg\": %.4f}, "
                 "\"scan_points\": %zu, \"region_vertices\": %zu, \"objects\": [",
                 n == 0 ? "" : ",", n, json_string(node.name.text).c_str(), node.pose_in_map.x_mm,
                 node.pose_in_map.y_mm, algo::rad_to_deg(node.pose_in_map.theta_rad), node.scan_mm.size(),
                 node.region_mm.size());
    for (std::size_t k = 0; k < node.objects.size(); ++k) {
      const algo::MapObject& o = map.object(node.objects[k]);
      std::fprintf(out, "%s{\"label\": %s, \"features\": %u, \"centroid_mm\": [%.1f, %.1f, %.1f]}",
                   k == 0 ? "" : ", ", json_string(o.label.text).c_str(),
                   static_cast<unsigned>(o.feature_count), o.centroid_mm.x_mm, o.centroid_mm.y_mm,
                   o.centroid_mm.z_mm);
    }
    std::fprintf(out, "]}");
  }
  std::fprintf(out, "\n  ],\n  \"edges\": [");
  for (std::size_t k = 0; k < map.edges().size(); ++k) {
    const algo::MapEdge& e = map.edges()[k];
    std::fprintf(out,
                 "%s\n    {\"from\": %u, \"to\": %u, \"x_mm\": %.3f, \"y_mm\": %.3f, \"theta_deg\": %.4f}",
                 k == 0 ? "" : ",", static_cast<unsigned>(e.from), static_cast<unsigned>(e.to),
                 e.to_in_from.x_mm, e.to_in_from.y_mm, algo::rad_to_deg(e.to_in_from.theta_rad));
  }
  std::fprintf(out, "\n  ]\n}\n");
}

}  // namespace

int info_command(const LoadedMap& m, const std::string& path, bool json, std::FILE* out) {
  if (json) {
    json_info(m, path, out);
  } else {
    text_info(m, path, out);
  }
  return kMapOk;
}

}  // namespace hybridloc::tools
