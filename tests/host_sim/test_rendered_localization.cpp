// The camera from pixels end to end (rendered_camera.h): features found by PCA-SIFT in rendered
// images with stereo depth land on the objects the object-id image labels them with; a map built
// from rendered images at the home's nodes has landmarks, and rendered scenes at a few places
// localize to the right node with small errors.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/textures.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

// The home, its pictures, renderer and camera.
struct Rig {
  World world = builtin_home();
  TextureSet textures;
  std::unique_ptr<Simulator> sim;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<RenderedCamera> camera;
  std::string error;
  bool ok = false;
  Rig() {
    if (!load_textures(world, std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/textures", &textures, &error))
      return;
    sim = std::make_unique<Simulator>(world);
    renderer = std::make_unique<Renderer>(world, textures);
    camera = std::make_unique<RenderedCamera>(*renderer);
    ok = camera->init(default_eigenspace_path(), &error);
  }
};

int object_index(const World& w, const char* label) {
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    if (w.objects[i].label == label) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

// clang-format off
TEST_GROUP(RenderedCamera) {
  std::unique_ptr<Rig> rig;
  void setup() override {
    rig = std::make_unique<Rig>();
    CHECK_TRUE_TEXT(rig->ok, rig->error.c_str());
  }
  void teardown() override { rig.reset(); }
};
// clang-format on

TEST(RenderedCamera, FeaturesFromPixelsLieOnTheObjectTheyAreLabelledWith) {
  Rig& r = *rig;
  const NodeSpec& hall = r.world.nodes[1];  // (1500, 1500), heading 0: the frame is the world's, shifted
  std::vector<algo::Feature> features;
  std::vector<FeatureTruth> truth;
  LONGS_EQUAL(static_cast<int>(Status::kOk),
              static_cast<int>(r.camera->observe_features(hall.pose, 1, &features, &truth)));
  LONGS_EQUAL(features.size(), truth.size());
  // Poster A on the west wall: front face at world x = 120 mm, y 700..1500, z 800..1800.
  const int a = object_index(r.world, "A");
  std::vector<double> off_face;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (truth[i].object != a) continue;
    const double x = features[i].position_mm.x_mm + hall.pose.x_mm,
                 y = features[i].position_mm.y_mm + hall.pose.y_mm;
    const double z = features[i].position_mm.z_mm;
    off_face.push_back(std::fabs(x - 120.0));
    CHECK(y > 700.0 - 30.0 && y < 1500.0 + 30.0);
    CHECK(z > 800.0 - 30.0 && z < 1800.0 + 30.0);
    CHECK(truth[i].direction == 3 || truth[i].direction == 4 ||
          truth[i].direction == 5);  // it is behind-left
  }
  // Measured: 357 features on A, 1.4 m away; median 2 mm, 95 % within 7 mm of the face's plane.
  CHECK(off_face.size() > 200);
  std::sort(off_face.begin(), off_face.end());
  CHECK(off_face[off_face.size() / 2] < 5.0);
  CHECK(off_face[off_face.size() * 95 / 100] < 15.0);
}

TEST(RenderedCamera, RenderedMapLocalizesRenderedScenesAtTheRightNode) {
  Rig& r = *rig;
  auto map = std::make_unique<algo::Map>();
  MapBuildOptions mo;
  mo.rendered = r.camera.get();
  MapBuildReport report;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(build_map(*r.sim, mo, map.get(), &report)));
  for (const MapBuildReport::NodeEntry& n : report.nodes) CHECK_TEXT(n.objects.size() >= 2, n.name.c_str());

  auto localizer = std::make_unique<algo::Localizer>();
  auto obs = std::make_unique<algo::Observation>();
  auto result = std::make_unique<algo::LocalizationResult>();
  algo::Rng pick(2024);
  for (int i = 0; i < 4; ++i) {
    algo::Pose2 truth;
    std::string why;
    CHECK_TEXT(random_free_pose(*r.sim, pick, &truth, &why), why.c_str());
    algo::Rng rng(100 + static_cast<std::uint64_t>(i));
    LONGS_EQUAL(static_cast<int>(Status::kOk),
                static_cast<int>(observe_rendered(*r.sim, *r.camera, truth, rng, obs.get())));
    algo::LocalizerConfig cfg;
    cfg.fine.seed = 7 + static_cast<std::uint64_t>(i);
    LONGS_EQUAL(
        static_cast<int>(Status::kOk),
        static_cast<int>(localizer->localize(*map, *obs, cfg, Span<algo::ParticleSnapshot>(), result.get())));
    const int true_node = r.sim->region_of(Vec2{truth.x_mm, truth.y_mm});
    LONGS_EQUAL(true_node, result->node);
    const algo::Pose2 est =
        algo::compose(r.world.nodes[static_cast<std::size_t>(result->node)].pose, result->pose);
    // Measured at these four places: at most 6.7 mm and 0.22 deg off (world frame); over 150
    // places (hybridloc-sim experiments) median 2.8 / 3.3 mm, 0.06 deg, 95 % within 14 mm, 0.24 deg.
    DOUBLES_EQUAL(truth.x_mm, est.x_mm, 20.0);
    DOUBLES_EQUAL(truth.y_mm, est.y_mm, 20.0);
    DOUBLES_EQUAL(0.0, algo::rad_to_deg(algo::wrap_angle_rad(est.theta_rad - truth.theta_rad)), 0.5);
  }
}
