// `hybridloc-sim record`: the mapper drives from node point to node point of a world and records what
// the robot's sensors give (mapper_walk.h); `hybridloc-map build --recording FILE` makes the map.
//   hybridloc-sim record (--world FILE | --builtin home) --out FILE [--seed N]
//                        [--camera rendered|features] [--textures DIR] [--eigenspace FILE] [--no-regions]
#include "record_command.h"

#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

#include "hybridloc/mapping/recording_file.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"
#include "world_arg.h"

namespace hybridloc::sim {
namespace {

int usage(const std::string& why) {
  std::cerr
      << "hybridloc-sim record: " << why << "\n"
      << "usage: hybridloc-sim record (--world FILE | --builtin home) --out FILE [--seed N]\n"
         "                            [--camera rendered|features] [--textures DIR] [--eigenspace FILE]\n"
         "                            [--no-regions] [--no-stations]\n";
  return 2;
}

}  // namespace

int run_record(int argc, char** argv) {
  std::string world_path, builtin, out, camera = "rendered", textures_dir, eigenspace;
  MapperWalkOptions walk;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-regions") {
      walk.draw_regions = false;
      continue;
    }
    if (a == "--no-stations") {  // the camera and a scan at the node points only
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
    } else if (a == "--seed") {
      if (!parse_seed(v, &walk.seed)) return usage("--seed needs a non-negative integer");
    } else if (a == "--camera") {
      if (v != "rendered" && v != "features") return usage("--camera needs rendered or features");
      camera = v;
    } else if (a == "--textures") {
      textures_dir = v;
    } else if (a == "--eigenspace") {
      eigenspace = v;
    } else {
      return usage("unknown option " + a);
    }
  }
  if (world_path.empty() == builtin.empty() || out.empty()) {
    return usage("needs one of --world FILE or --builtin home, and --out FILE");
  }
  World world;
  if (!builtin.empty()) {
    if (builtin != "home") return usage("unknown built-in world '" + builtin + "' (there is: home)");
    world = builtin_home();
  } else {
    std::string error;
    if (!load_world(world_path, &world, &error)) {
      std::cerr << "hybridloc-sim record: " << error << "\n";
      return 1;
    }
  }
  const Simulator sim(world);
  RenderedRig rig;
  if (camera == "rendered") {
    std::string error;
    if (!make_rendered_rig(world, textures_dir, eigenspace, &rig, &error)) {
      std::cerr << "hybridloc-sim record: " << error << "\n";
      return 1;
    }
    walk.rendered = rig.camera.get();
  }
  mapping::Recording rec;
  MapperWalkReport report;
  const Status s = record_mapping(sim, walk, &rec, &report);
  if (s != Status::kOk) {
    std::cerr << "hybridloc-sim record: world '" << world.name
              << "': " << (report.failure.empty() ? status_message(s) : report.failure) << "\n";
    return 1;
  }
  std::string error;
  if (!mapping::write_recording(out, rec, &error)) {
    std::cerr << "hybridloc-sim record: " << error << "\n";
    return 1;
  }
  std::size_t features = 0, labelled = 0;
  for (const mapping::RecordedNode& n : rec.nodes) {
    features += n.features.size();
    for (const mapping::RecordedFeature& f : n.features) labelled += f.label.empty() ? 0 : 1;
  }
  std::cout << "wrote " << out << ": world '" << world.name << "', " << camera << " camera, "
            << rec.nodes.size() << " nodes, "
            << (report.stations == 0
                    ? std::string()
                    : std::to_string(report.stations) + (report.stations == 1 ? " station, " : " stations, "))
            << rec.scans.size() << " scans along " << static_cast<long>(report.path_mm / 1000.0 + 0.5)
            << " m, " << features << " features (" << labelled << " labelled), regions "
            << (walk.draw_regions ? "drawn" : "left to the map builder") << "\n";
  return 0;
}

}  // namespace hybridloc::sim
