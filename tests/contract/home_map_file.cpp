#include "home_map_file.h"

#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace hybridloc::test {
namespace {

char g_map_path[2][64];  // plain buffers: CppUTest's leak check sees no test-owned string
algo::Map g_map;

}  // namespace

std::string home_map_file(HomeMapCamera camera) {
  char* path = g_map_path[camera == HomeMapCamera::kRendered ? 0 : 1];
  if (path[0] != '\0') return path;
  const sim::World world = sim::builtin_home();
  const sim::Simulator simulator(world);
  sim::MapBuildOptions options;
  sim::TextureSet textures;
  std::string error;
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::RenderedCamera> rendered;
  if (camera == HomeMapCamera::kRendered) {
    CHECK_TEXT(sim::load_textures(world, "", &textures, &error), error.c_str());
    renderer = std::make_unique<sim::Renderer>(world, textures);
    rendered = std::make_unique<sim::RenderedCamera>(*renderer);
    CHECK_TEXT(rendered->init(sim::default_eigenspace_path(), &error), error.c_str());
    options.rendered = rendered.get();
  }
  CHECK(sim::build_map(simulator, options, &g_map) == Status::kOk);
  std::vector<std::uint8_t> bytes(algo::map_image_bytes(g_map));
  std::size_t written = 0;
  CHECK(algo::encode_map_image(g_map, Span<std::uint8_t>(bytes.data(), bytes.size()), &written) ==
        Status::kOk);
  char tmpl[] = "/tmp/hybridloc-fw-home-map-XXXXXX";
  const int fd = mkstemp(tmpl);
  CHECK(fd >= 0);
  CHECK(write(fd, bytes.data(), written) == static_cast<ssize_t>(written));
  close(fd);
  std::snprintf(path, sizeof g_map_path[0], "%s", tmpl);
  return path;
}

}  // namespace hybridloc::test
