// `hybridloc-map build`: records a map in the simulator (host_sim's build_map: a scan and the camera
// at every node point of a world) and writes its image. --camera rendered (the default) renders the
// camera's images and takes PCA-SIFT features from them, as the firmware does with its camera;
// --camera features uses the feature-level camera (made-up descriptors).
// Called by map_tool.cpp.
#include <cstdlib>

#include <memory>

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
}  // namespace

int build_command(const std::vector<std::string>& args, std::FILE* out, std::FILE* err) {
  std::string world_path, builtin, out_path, camera = "rendered", textures_dir, eigenspace;
  sim::MapBuildOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    if (args[i] == "--world" && has_value) {
      world_path = args[++i];
    } else if (args[i] == "--builtin" && has_value) {
      builtin = args[++i];
    } else if (args[i] == "--out" && has_value) {
      out_path = args[++i];
    } else if (args[i] == "--camera" && has_value) {
      camera = args[++i];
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
  if (world_path.empty() == builtin.empty() || out_path.empty()) {
    std::fprintf(err, "hybridloc-map build: needs one of --world FILE or --builtin home, and --out FILE\n");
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
    if (!sim::load_world(world_path, &world, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
  }
  const sim::Simulator simulator(world);
  sim::TextureSet textures;
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::RenderedCamera> rendered;
  if (camera == "rendered") {
    std::string error;
    if (!sim::load_textures(world, textures_dir, &textures, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    renderer = std::make_unique<sim::Renderer>(world, textures);
    rendered = std::make_unique<sim::RenderedCamera>(*renderer);
    if (!rendered->init(eigenspace.empty() ? sim::default_eigenspace_path() : eigenspace, &error)) {
      std::fprintf(err, "hybridloc-map build: %s\n", error.c_str());
      return kMapFileError;
    }
    options.rendered = rendered.get();
  }
  sim::MapBuildReport report;
  const Status s = sim::build_map(simulator, options, &g_built, &report);
  if (s != Status::kOk) {
    std::fprintf(err, "hybridloc-map build: the map of world '%s' cannot be built: %s\n", world.name.c_str(),
                 report.failure.empty() ? status_message(s) : report.failure.c_str());
    return kMapInvalidMap;
  }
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
  std::fprintf(
      out, "wrote %s: world '%s', %s camera, %zu nodes, %zu objects, %zu features, %zu edges, %zu bytes\n",
      out_path.c_str(), world.name.c_str(), camera.c_str(), g_built.node_count(), g_built.object_count(),
      g_built.features().size(), g_built.edges().size(), written);
  return kMapOk;
}

}  // namespace hybridloc::tools
