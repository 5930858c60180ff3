// `hybridloc-sim walk`: the path `hybridloc-sim record` drives (mapper_walk.h), written as the requests
// a mapper sends the firmware (`hybridloc-fw --board sim --sim-world W --stdio < walk.jsonl`) to record
// the walk itself as an MCAP file.
//   hybridloc-sim walk (--world FILE | --builtin home) --out walk.jsonl [--seed N] [--path walk.mcap]
//                      [--no-stations]
#include "walk_command.h"

#include <cstdint>
#include <fstream>
#include <iostream>
#include <string>

#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/walk_requests.h"
#include "world_arg.h"

namespace hybridloc::sim {
namespace {

int usage(const std::string& why) {
  std::cerr << "hybridloc-sim walk: " << why << "\n"
            << "usage: hybridloc-sim walk (--world FILE | --builtin home) --out walk.jsonl [--seed N]\n"
               "                          [--path walk.mcap] [--no-stations]\n";
  return 2;
}

}  // namespace

int run_walk(int argc, char** argv) {
  std::string world_path, builtin, out, record_path = "walk.mcap";
  MapperWalkOptions walk;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-stations") {  // the node points only, as `record --no-stations`
      walk.station_reach_mm = 0.0;
      continue;
    }
    if (i + 1 >= argc) return usage("missing value after " + a);
    const std::string v = argv[++i];
    if (a == "--world") {
      world_path = v;
    } else if (a == "--builtin") {
      builtin = v;
    } else if (a == "--out") {
      out = v;
    } else if (a == "--path") {
      if (v.empty()) return usage("--path needs a file name");
      record_path = v;
    } else if (a == "--seed") {  // as `record --seed` (the path does not depend on it)
      if (!parse_seed(v, &walk.seed)) return usage("--seed needs a non-negative integer");
    } else {
      return usage("unknown option " + a);
    }
  }
  if (out.empty()) return usage("needs --out FILE");
  World world;
  std::string error;
  if (!load_world_arg(world_path, builtin, &world, &error)) {
    if (world_path.empty() == builtin.empty() || !builtin.empty()) return usage(error);  // as `record`
    std::cerr << "hybridloc-sim walk: " << error << "\n";
    return 1;
  }
  const Simulator sim(world);
  WalkPlan plan;
  const Status s = plan_mapping_walk(sim, walk, &plan);
  if (s != Status::kOk) {
    std::cerr << "hybridloc-sim walk: world '" << world.name
              << "': " << (plan.failure.empty() ? status_message(s) : plan.failure) << "\n";
    return 1;
  }
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  file << walk_requests(world, plan, record_path);
  file.close();
  if (!file) {
    std::cerr << "hybridloc-sim walk: " << out << ": cannot write the file\n";
    return 1;
  }
  std::size_t waypoints = 0;
  for (const WalkStep& step : plan.steps) waypoints += step.kind == WalkStepKind::kWaypoint ? 1 : 0;
  std::cout << "wrote " << out << ": world '" << world.name << "', " << world.nodes.size() << " nodes, "
            << plan.stations << (plan.stations == 1 ? " station, " : " stations, ") << waypoints
            << " waypoints, recording to " << record_path << "\n";
  return 0;
}

}  // namespace hybridloc::sim
