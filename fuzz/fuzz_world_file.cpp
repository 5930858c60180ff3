// World files (host_sim): arbitrary bytes parse or are refused with a short "NAME:LINE: message";
// a parsed world holds no more than the localizer can (nodes, region vertices, scan beams), and its
// formatted text parses back and formats to the same text (a round trip to a fixed point).
#include <cmath>
#include <string>

#include "fuzz_util.h"
#include "hybridloc/algo/config.h"
#include "hybridloc/sim/world.h"

using namespace hybridloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::World w;
  std::string error;
  if (!sim::parse_world(text, "fuzz.world", &w, &error)) {
    fuzz::require(error.rfind("fuzz.world:", 0) == 0);
    fuzz::require(error.size() < 400);  // never an echo of a long input
    return 0;
  }
  fuzz::require(error.empty());
  fuzz::require(w.nodes.size() <= algo::kMaxNodes);
  double beams = 0.0;
  for (const sim::LaserSpec& l : w.lasers) beams += std::floor(l.fov_deg / l.step_deg + 1e-9) + 1.0;
  fuzz::require(beams <= static_cast<double>(algo::kMaxScanPoints));
  for (const sim::NodeSpec& n : w.nodes)
    fuzz::require(n.region.vertices_mm.size() <= algo::kMaxRegionVertices);

  const std::string once = sim::format_world(w);
  sim::World again;
  std::string again_error;
  fuzz::require(sim::parse_world(once, "formatted", &again, &again_error));
  fuzz::require(sim::format_world(again) == once);
  return 0;
}
