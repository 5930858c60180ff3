// The map image of the built-in home's map (host_sim's map builder): the decoded map is
// the built map, field by field, and decoding it allocates nothing.
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "support/heap_guard.h"
#include "support/map_compare.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {
algo::Map g_built;  // megabytes: static storage
algo::Map g_loaded;
algo::MapImageDecoder g_decoder;
std::uint8_t g_image[512 * 1024];
}  // namespace

TEST_GROUP(MapImageHome){};

TEST(MapImageHome, DecodedHomeMapEqualsTheBuiltMap) {
  const sim::Simulator home(sim::builtin_home());
  CHECK(sim::build_map(home, sim::MapBuildOptions{}, &g_built) == Status::kOk);
  std::size_t n = 0;
  CHECK(algo::encode_map_image(g_built, Span<std::uint8_t>(g_image, sizeof g_image), &n) == Status::kOk);
  LONGS_EQUAL(algo::map_image_bytes(g_built), n);

  test::HeapGuard guard;
  const Status s = g_decoder.decode(Span<const std::uint8_t>(g_image, n), &g_loaded);
  const std::size_t allocations = guard.stop();
  CHECK_TEXT(s == Status::kOk, g_decoder.reason());
  LONGS_EQUAL(0, allocations);
  STRCMP_EQUAL("", test::map_difference(g_built, g_loaded));
  // The node poses are the world's node points (the mapper put the first one on its floor plan, the
  // world's frame; the others come from scan matching, within 45 mm and 0.8 deg).
  const sim::World& w = home.world();
  LONGS_EQUAL(w.nodes.size(), g_loaded.node_count());
  DOUBLES_EQUAL(w.nodes[0].pose.x_mm, g_loaded.node(0).pose_in_map.x_mm, 0.0);
  DOUBLES_EQUAL(w.nodes[0].pose.theta_rad, g_loaded.node(0).pose_in_map.theta_rad, 0.0);
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    STRCMP_EQUAL(w.nodes[i].name.c_str(), g_loaded.node(i).name.text);
    DOUBLES_EQUAL(w.nodes[i].pose.x_mm, g_loaded.node(i).pose_in_map.x_mm, 45.0);
    DOUBLES_EQUAL(w.nodes[i].pose.y_mm, g_loaded.node(i).pose_in_map.y_mm, 45.0);
    DOUBLES_EQUAL(0.0,
                  algo::wrap_angle_rad(w.nodes[i].pose.theta_rad - g_loaded.node(i).pose_in_map.theta_rad),
                  algo::deg_to_rad(0.8));
  }
}
