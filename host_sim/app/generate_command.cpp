// `hybridloc-sim generate`: writes a random floor plan with look-alike rooms in the world format
// (docs/world-generator.md).
//   hybridloc-sim generate --kind apartment|office --seed N [--people N] --out FILE
#include "generate_command.h"

#include <cstdint>
#include <fstream>
#include <iostream>
#include <string>

#include "hybridloc/sim/world.h"
#include "hybridloc/sim/world_generator.h"

namespace hybridloc::sim {
namespace {

int usage(const std::string& why) {
  std::cerr << "hybridloc-sim generate: " << why << "\n"
            << "usage: hybridloc-sim generate --kind apartment|office --seed N [--people N] --out FILE\n";
  return 2;
}

bool whole(const std::string& s, std::uint64_t max, std::uint64_t* v) {
  if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  *v = std::stoull(s);
  return *v <= max;
}

}  // namespace

int run_generate(int argc, char** argv) {
  GeneratorOptions opt;
  bool have_kind = false, have_seed = false;
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage("missing value after " + a);
    const std::string v = argv[++i];
    std::uint64_t n = 0;
    if (a == "--kind") {
      if (!parse_world_kind(v, &opt.kind)) return usage("--kind needs apartment or office");
      have_kind = true;
    } else if (a == "--seed") {
      if (!whole(v, 999999999999999999ull, &opt.seed)) return usage("--seed needs a non-negative integer");
      have_seed = true;
    } else if (a == "--people") {
      if (!whole(v, 10, &n)) return usage("--people needs 0..10");
      opt.people = static_cast<int>(n);
    } else if (a == "--out") {
      out = v;
    } else {
      return usage("unknown option " + a);
    }
  }
  if (!have_kind || !have_seed || out.empty()) return usage("needs --kind, --seed and --out");
  World w;
  std::string error;
  if (!generate_world(opt, &w, &error)) {
    std::cerr << "hybridloc-sim generate: " << error << "\n";
    return 1;
  }
  std::ofstream f(out, std::ios::binary | std::ios::trunc);
  f << format_world(w);
  f.close();
  if (!f) {
    std::cerr << "hybridloc-sim generate: cannot write " << out << "\n";
    return 1;
  }
  std::cout << "wrote " << out << ": " << world_kind_name(opt.kind) << " '" << w.name << "', " << w.width_mm
            << " x " << w.height_mm << " mm, " << w.nodes.size() << " rooms, " << w.objects.size()
            << " objects, " << w.people.size() << " people\n";
  return 0;
}

}  // namespace hybridloc::sim
