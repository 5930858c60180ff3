// `hybridloc-sim label-truth`: reads the recording's views (an MCAP walk the firmware recorded, or a
// text recording of `hybridloc-sim record`), places each on the walk's plan (the node point or the k-th
// station of its node), renders its object-id image as the simulated camera took it and writes the outlines
// of the objects in it as the labels file (docs/recording-format.md, "Labels file").
//   hybridloc-sim label-truth (--world FILE | --builtin home) --recording walk.mcap --out labels.json
//                             [--seed N]
// The walk's plan has the stations whether or not the walk stood at them (--no-stations): the node
// points are the same and a recording without stations asks for none.
#include "label_truth_command.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording_file.h"
#include "hybridloc/sim/label_truth.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"
#include "world_arg.h"

namespace hybridloc::sim {
namespace {

int usage(const std::string& why) {
  std::cerr << "hybridloc-sim label-truth: " << why << "\n"
            << "usage: hybridloc-sim label-truth (--world FILE | --builtin home) --recording walk.mcap\n"
               "                                 --out labels.json [--seed N]\n";
  return 2;
}

// An MCAP file starts with its magic; anything else is read as a text recording.
bool is_mcap(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char head[8] = {};
  f.read(head, sizeof head);
  return f.gcount() == 8 && std::memcmp(head, "\x89MCAP0\r\n", 8) == 0;
}

bool read_views(const World& world, const std::string& path, std::vector<TruthView>* views,
                std::string* error) {
  mapping::Recording rec;
  if (is_mcap(path)) {
    mapping::McapReadOptions options;
    options.thin = false;  // only the views matter here
    if (!mapping::read_mcap_recording(path, options, &rec, nullptr, error)) return false;
  } else if (!mapping::load_recording(path, &rec, error)) {
    return false;
  }
  return recording_views(world, rec, views, error);
}

}  // namespace

int run_label_truth(int argc, char** argv) {
  std::string world_path, builtin, recording, out;
  MapperWalkOptions walk;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage("missing value after " + a);
    const std::string v = argv[++i];
    if (a == "--world") {
      world_path = v;
    } else if (a == "--builtin") {
      builtin = v;
    } else if (a == "--recording") {
      recording = v;
    } else if (a == "--out") {
      out = v;
    } else if (a == "--seed") {  // as the walk's (the places do not depend on it)
      if (!parse_seed(v, &walk.seed)) return usage("--seed needs a non-negative integer");
    } else {
      return usage("unknown option " + a);
    }
  }
  if (recording.empty() || out.empty()) return usage("needs --recording FILE and --out FILE");
  World world;
  std::string error;
  if (!load_world_arg(world_path, builtin, &world, &error)) {
    if (world_path.empty() == builtin.empty() || !builtin.empty()) return usage(error);  // as `record`
    std::cerr << "hybridloc-sim label-truth: " << error << "\n";
    return 1;
  }
  const Simulator sim(world);
  WalkPlan plan;
  std::vector<TruthView> views;
  const Status s = plan_mapping_walk(sim, walk, &plan);
  if (s != Status::kOk)
    error = "world '" + world.name + "': " + (plan.failure.empty() ? status_message(s) : plan.failure);
  const TextureSet no_pictures;  // the object-id image does not depend on the pictures
  const Renderer renderer(world, no_pictures);
  mapping::Labels labels;
  LabelTruthReport report;
  if (s != Status::kOk || !read_views(world, recording, &views, &error) ||
      !label_truth(sim, renderer, plan, views, OutlineOptions{}, &labels, &report, &error) ||
      !mapping::write_labels(out, labels, &error)) {
    std::cerr << "hybridloc-sim label-truth: " << error << "\n";
    return 1;
  }
  std::cout << "wrote " << out << ": world '" << world.name << "', " << labels.nodes.size() << " nodes, "
            << report.views << " views, " << report.polygons << " polygons (" << report.outlines.specks
            << " specks skipped)\n";
  return 0;
}

}  // namespace hybridloc::sim
