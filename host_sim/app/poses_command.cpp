// `hybridloc-sim poses [--world FILE] --count N --seed S`: N random free poses (the experiments'
// random_free_pose: inside the world, away from walls and objects) as "x_mm y_mm theta_deg" lines.
#include "poses_command.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {
namespace {

bool whole_number(const char* text, unsigned long long max, unsigned long long* out) {
  if (text == nullptr || *text < '0' || *text > '9') return false;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (*end != '\0' || v > max) return false;
  *out = v;
  return true;
}

}  // namespace

int run_poses(int argc, char** argv) {
  std::string world_path;
  unsigned long long count = 0, seed = 1;
  bool have_count = false;
  for (int i = 0; i < argc; i += 2) {  // every option takes a value
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--world" && v != nullptr) {
      world_path = v;
    } else if (a == "--count" && whole_number(v, 100000, &count) && count > 0) {
      have_count = true;
    } else if (a == "--seed" && whole_number(v, ~0ull, &seed)) {
    } else {
      std::fprintf(
          stderr,
          "hybridloc-sim poses: bad or unknown option '%s' (--world FILE --count 1..100000 --seed N)\n",
          a.c_str());
      return 2;
    }
  }
  if (!have_count) {
    std::fprintf(stderr, "hybridloc-sim poses: needs --count N\n");
    return 2;
  }
  World world;
  std::string error;
  if (world_path.empty()) {
    world = builtin_home();
  } else if (!load_world(world_path, &world, &error)) {
    std::fprintf(stderr, "hybridloc-sim poses: %s\n", error.c_str());
    return 2;
  }
  const Simulator sim(world);
  algo::Rng rng(seed);
  for (unsigned long long k = 0; k < count; ++k) {
    algo::Pose2 p;
    if (!random_free_pose(sim, rng, &p, &error)) {
      std::fprintf(stderr, "hybridloc-sim poses: %s\n", error.c_str());
      return 1;
    }
    std::printf("%.1f %.1f %.2f\n", p.x_mm, p.y_mm, p.theta_rad * 180.0 / 3.14159265358979323846);
  }
  return std::fflush(stdout) == 0 ? 0 : 2;
}

}  // namespace hybridloc::sim
