// `hybridloc-sim render`: the rendered camera's two eyes at one pose and pan direction, as PNG files
// (what the robot's camera sees in the simulated world; the benchmark's rendered home image).
//   hybridloc-sim render [--world FILE] [--textures DIR] --x-mm X --y-mm Y --theta-deg T
//                        [--direction K] [--seed N] --left OUT.png [--right OUT.png]
#include "render_command.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "hybridloc/sim/picture_file.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {
namespace {

int fail(const std::string& why) {
  std::cerr << "hybridloc-sim render: " << why << "\n";
  return 2;
}

bool number(const std::string& s, double lo, double hi, double* v) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) return false;
  *v = x;
  return true;
}

bool save(const RenderedView& view, const std::string& path, std::string* error) {
  Picture p;
  p.width_px = view.width_px;
  p.height_px = view.height_px;
  p.gray = view.gray;
  return write_png(path, p, error);
}

}  // namespace

int run_render(int argc, char** argv) {
  std::string world_path, textures, left, right;
  double x = NAN, y = NAN, theta_deg = NAN, direction = 0, seed = 1;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return fail("missing value after " + a);
    const std::string v = argv[++i];
    if (a == "--world") {
      world_path = v;
    } else if (a == "--textures") {
      textures = v;
    } else if (a == "--left") {
      left = v;
    } else if (a == "--right") {
      right = v;
    } else if (a == "--x-mm") {
      if (!number(v, -1e7, 1e7, &x)) return fail("--x-mm needs a number");
    } else if (a == "--y-mm") {
      if (!number(v, -1e7, 1e7, &y)) return fail("--y-mm needs a number");
    } else if (a == "--theta-deg") {
      if (!number(v, -3600, 3600, &theta_deg)) return fail("--theta-deg needs a number");
    } else if (a == "--direction") {
      if (!number(v, 0, 35, &direction) || direction != std::floor(direction))
        return fail("--direction needs 0..35");
    } else if (a == "--seed") {
      if (!number(v, 0, 1e15, &seed) || seed != std::floor(seed)) return fail("--seed needs a whole number");
    } else {
      return fail("unknown option " + a);
    }
  }
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta_deg) || left.empty()) {
    return fail("needs --x-mm, --y-mm, --theta-deg and --left");
  }
  World world;
  std::string error;
  if (world_path.empty()) {
    world = builtin_home();
  } else if (!load_world(world_path, &world, &error)) {
    return fail(error);
  }
  if (static_cast<int>(direction) >= world.camera.directions)
    return fail("--direction beyond the world's camera");
  TextureSet set;
  if (!load_textures(world, textures, &set, &error)) return fail(error);
  const Renderer renderer(world, set);
  RenderOptions options;
  options.seed = static_cast<std::uint64_t>(seed);
  const algo::Pose2 pose{x, y, theta_deg * algo::kPi / 180.0};
  RenderedView view;
  renderer.render_eye(pose, static_cast<int>(direction), Eye::kLeft, options, &view);
  if (!save(view, left, &error)) return fail(error);
  if (!right.empty()) {
    renderer.render_eye(pose, static_cast<int>(direction), Eye::kRight, options, &view);
    if (!save(view, right, &error)) return fail(error);
  }
  std::cout << "rendered " << view.width_px << " x " << view.height_px << " px: " << left
            << (right.empty() ? "" : " and " + right) << "\n";
  return 0;
}

}  // namespace hybridloc::sim
