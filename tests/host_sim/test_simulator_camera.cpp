// The simulated camera at feature level: where features are measured, what
// hides them (walls, people, facing away, field of view, range, removal), the
// detection rate, stereo depth noise, descriptor noise and identical twins.
#include <cmath>
#include <map>
#include <vector>

#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/simulator.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

algo::Observation g_obs;  // big: static storage

Polygon rect(double x0, double y0, double x1, double y1) {
  return Polygon{{Vec2{x0, y0}, Vec2{x1, y0}, Vec2{x1, y1}, Vec2{x0, y1}}};
}

ObjectSpec panel(double x_mm, double y_mm, double yaw_deg, int features, std::uint32_t seed) {
  ObjectSpec o;
  o.label = "P";
  o.kind = ObjectKind::kPanel;
  o.x_mm = x_mm;
  o.y_mm = y_mm;
  o.base_z_mm = 1000.0;
  o.yaw_rad = algo::deg_to_rad(yaw_deg);
  o.width_mm = 400.0;
  o.depth_mm = 20.0;
  o.height_mm = 400.0;
  o.feature_count = features;
  o.appearance_seed = seed;
  return o;
}

// No clutter, no noise, every visible feature detected.
World quiet_world() {
  World w;
  w.name = "camera";
  w.camera.detection_probability = 1.0;
  w.camera.descriptor_noise = 0.0;
  w.camera.disparity_noise_px = 0.0;
  w.camera.pixel_noise_px = 0.0;
  w.camera.clutter_per_m = 0.0;
  return w;
}

// A 50-feature panel 2 m ahead of the robot, facing it.
const algo::Pose2 kRobot{1000.0, 2500.0, 0.0};
World panel_ahead_world() {
  World w = quiet_world();
  w.objects.push_back(panel(3000.0, 2500.0, 180.0, 50, 1));
  return w;
}

int seen_object_features(const Simulator& sim, const algo::Pose2& robot, std::uint64_t seed = 1) {
  algo::Rng rng(seed);
  std::vector<FeatureTruth> truth;
  (void)sim.observe_features(robot, rng, &truth);
  int n = 0;
  for (const FeatureTruth& t : truth) n += t.object >= 0 ? 1 : 0;
  return n;
}

// World point in the frame of a robot at `robot`.
void to_robot(const algo::Pose2& robot, const double w[3], double r[3]) {
  const double c = std::cos(robot.theta_rad), s = std::sin(robot.theta_rad);
  const double dx = w[0] - robot.x_mm, dy = w[1] - robot.y_mm;
  r[0] = c * dx + s * dy;
  r[1] = -s * dx + c * dy;
  r[2] = w[2];
}

// Standard deviation of the forward (robot x) error of all features seen by a
// robot `distance_mm` in front of the panel, over `views` observations.
double forward_error_sigma(double distance_mm, int views) {
  World w = panel_ahead_world();
  w.camera.disparity_noise_px = 0.3;
  w.camera.pixel_noise_px = 0.3;
  const Simulator sim(w);
  const algo::Pose2 robot{3000.0 - distance_mm, 2500.0, 0.0};
  algo::Rng rng(21);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 0; v < views; ++v) {
    std::vector<FeatureTruth> truth;
    const std::vector<algo::Feature> fs = sim.observe_features(robot, rng, &truth);
    for (std::size_t i = 0; i < fs.size(); ++i) {
      double pw[3], pr[3];
      sim.object_feature(static_cast<std::size_t>(truth[i].object), truth[i].feature, pw, nullptr);
      to_robot(robot, pw, pr);
      const double e = fs[i].position_mm.x_mm - pr[0];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n;
  return std::sqrt(sum2 / n - mean * mean);
}

}  // namespace

TEST_GROUP(SimCamera){};

TEST(SimCamera, NoiseFreeFeaturesAreMeasuredWhereTheyAre) {
  const Simulator sim(panel_ahead_world());
  algo::Rng rng(1);
  std::vector<FeatureTruth> truth;
  const std::vector<algo::Feature> fs = sim.observe_features(kRobot, rng, &truth);
  LONGS_EQUAL(50, fs.size());  // all of them, once: the panel is in direction 0 only
  LONGS_EQUAL(fs.size(), truth.size());
  for (std::size_t i = 0; i < fs.size(); ++i) {
    LONGS_EQUAL(0, truth[i].object);
    LONGS_EQUAL(0, truth[i].direction);
    double pw[3], pr[3];
    sim.object_feature(0, truth[i].feature, pw, nullptr);
    to_robot(kRobot, pw, pr);
    DOUBLES_EQUAL(pr[0], fs[i].position_mm.x_mm, 1e-2);
    DOUBLES_EQUAL(pr[1], fs[i].position_mm.y_mm, 1e-2);
    DOUBLES_EQUAL(pr[2], fs[i].position_mm.z_mm, 1e-2);
    DOUBLES_EQUAL(1990.0, fs[i].position_mm.x_mm, 1e-2);  // the front face, 10 mm before the centre
    const algo::Descriptor d = sim.object_descriptor(0, truth[i].feature);
    DOUBLES_EQUAL(0.0, algo::squared_distance(d, fs[i].descriptor), 1e-10);
  }
}

TEST(SimCamera, TheRobotHeadingRotatesTheMeasurements) {
  const Simulator sim(panel_ahead_world());
  algo::Rng rng(1);
  // Turned left by 90 deg, the panel is on the robot's right (-y) in direction 6 (270 deg).
  std::vector<FeatureTruth> truth;
  const std::vector<algo::Feature> fs =
      sim.observe_features(algo::Pose2{1000, 2500, algo::kPi / 2}, rng, &truth);
  LONGS_EQUAL(50, fs.size());
  for (std::size_t i = 0; i < fs.size(); ++i) {
    LONGS_EQUAL(6, truth[i].direction);
    DOUBLES_EQUAL(-1990.0, fs[i].position_mm.y_mm, 1e-2);
  }
}

TEST(SimCamera, FeatureBehindAWallIsNotSeen) {
  World w = panel_ahead_world();
  w.obstacles.push_back(Obstacle{"wall", rect(2000, 0, 2100, 5000), 2500.0});
  LONGS_EQUAL(0, seen_object_features(Simulator(w), kRobot));
  // A low wall leaves the view free above it (the line of sight is above 1000 mm).
  w.obstacles.back().height_mm = 900.0;
  LONGS_EQUAL(50, seen_object_features(Simulator(w), kRobot));
}

TEST(SimCamera, FeatureFacingAwayIsNotSeen) {
  World w = quiet_world();
  w.objects.push_back(panel(3000.0, 2500.0, 0.0, 50, 1));  // front face towards +x, away from the robot
  LONGS_EQUAL(0, seen_object_features(Simulator(w), kRobot));
  w.objects[0].yaw_rad = algo::deg_to_rad(180.0 + 80.0);  // 80 deg incidence > 70
  LONGS_EQUAL(0, seen_object_features(Simulator(w), kRobot));
  w.objects[0].yaw_rad = algo::deg_to_rad(180.0 + 55.0);  // 55 deg incidence
  LONGS_EQUAL(50, seen_object_features(Simulator(w), kRobot));
}

TEST(SimCamera, PeopleHideFeaturesButAChildDoesNot) {
  World w = panel_ahead_world();
  w.people.push_back(PersonSpec{2000.0, 2500.0, 250.0, 1750.0});
  Simulator sim(w);
  LONGS_EQUAL(0, seen_object_features(sim, kRobot));
  sim.set_people({PersonSpec{2000.0, 2500.0, 250.0, 900.0}});
  LONGS_EQUAL(50, seen_object_features(sim, kRobot));
}

TEST(SimCamera, RemovedObjectIsNotSeenAndComesBack) {
  Simulator sim(panel_ahead_world());
  sim.set_object_present(0, false);
  LONGS_EQUAL(0, seen_object_features(sim, kRobot));
  sim.set_object_present(7, false);  // no such object: ignored
  sim.set_object_present(0, true);
  LONGS_EQUAL(50, seen_object_features(sim, kRobot));
}

TEST(SimCamera, OutOfViewAndOutOfRangeFeaturesAreNotSeen) {
  World w = panel_ahead_world();
  w.objects[0].base_z_mm = 2200.0;  // 2 m away the view reaches up to 1200 + 2000 tan(22.5) = 2028 mm
  LONGS_EQUAL(0, seen_object_features(Simulator(w), kRobot));
  w = panel_ahead_world();
  w.camera.max_range_mm = 1900.0;
  LONGS_EQUAL(0, seen_object_features(Simulator(w), kRobot));
}

TEST(SimCamera, DetectionRateIsTheConfiguredProbability) {
  World w = panel_ahead_world();
  w.objects[0].feature_count = 200;
  w.camera.detection_probability = 0.8;
  const Simulator sim(w);
  algo::Rng rng(8);
  int seen = 0;
  const int views = 50;
  for (int v = 0; v < views; ++v) seen += static_cast<int>(sim.observe_features(kRobot, rng).size());
  DOUBLES_EQUAL(0.8, seen / (200.0 * views), 0.01);  // sd of the estimate: 0.004
}

TEST(SimCamera, StereoDepthErrorGrowsWithTheSquareOfDepth) {
  const double at_2m = forward_error_sigma(2000.0, 200);
  const double at_4m = forward_error_sigma(4000.0, 200);
  // sigma_z = z^2 sigma_d / (f B) = 20 mm at 2 m, 80 mm at 4 m.
  DOUBLES_EQUAL(20.0, at_2m, 2.0);
  DOUBLES_EQUAL(4.0, at_4m / at_2m, 0.5);
}

TEST(SimCamera, DescriptorNoiseKeepsUnitLength) {
  World w = panel_ahead_world();
  w.camera.descriptor_noise = 0.05;
  const Simulator sim(w);
  algo::Rng rng(3);
  std::vector<FeatureTruth> truth;
  const std::vector<algo::Feature> fs = sim.observe_features(kRobot, rng, &truth);
  double mean_d2 = 0.0;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    algo::Descriptor zero;
    DOUBLES_EQUAL(1.0, algo::squared_distance(fs[i].descriptor, zero), 1e-5);
    mean_d2 += algo::squared_distance(fs[i].descriptor, sim.object_descriptor(0, truth[i].feature));
  }
  mean_d2 /= static_cast<double>(fs.size());
  // 36 components of sigma 0.05, then re-normalized: about 2 - 2 / sqrt(1.09) = 0.084.
  DOUBLES_EQUAL(0.084, mean_d2, 0.02);
}

TEST(SimCamera, AFeatureInTwoOverlappingDirectionsIsReportedTwice) {
  World w = quiet_world();
  const double a = algo::deg_to_rad(22.5);  // halfway between directions 0 and 1
  w.objects.push_back(panel(1000.0 + 2000.0 * std::cos(a), 2500.0 + 2000.0 * std::sin(a), 202.5, 30, 1));
  w.objects[0].width_mm = 200.0;
  const Simulator sim(w);
  algo::Rng rng(1);
  std::vector<FeatureTruth> truth;
  const std::vector<algo::Feature> fs = sim.observe_features(kRobot, rng, &truth);
  LONGS_EQUAL(60, fs.size());
  std::map<int, std::vector<std::size_t>> by_feature;
  for (std::size_t i = 0; i < fs.size(); ++i) by_feature[truth[i].feature].push_back(i);
  LONGS_EQUAL(30, by_feature.size());
  for (const auto& entry : by_feature) {
    LONGS_EQUAL(2, entry.second.size());
    const std::size_t i = entry.second[0], j = entry.second[1];
    LONGS_EQUAL(0, truth[i].direction);
    LONGS_EQUAL(1, truth[j].direction);
    DOUBLES_EQUAL(fs[i].position_mm.x_mm, fs[j].position_mm.x_mm, 1e-2);
    DOUBLES_EQUAL(fs[i].position_mm.y_mm, fs[j].position_mm.y_mm, 1e-2);
  }
}

TEST(SimCamera, SameAppearanceSeedGivesIdenticalFeatures) {
  World w = quiet_world();
  w.objects.push_back(panel(3000.0, 2500.0, 180.0, 40, 5));
  w.objects.push_back(panel(6000.0, 1000.0, 30.0, 40, 5));
  w.objects.push_back(panel(8000.0, 1000.0, 0.0, 40, 6));
  const Simulator sim(w);
  int differing = 0;
  for (int k = 0; k < 40; ++k) {
    const algo::Descriptor d0 = sim.object_descriptor(0, k), d1 = sim.object_descriptor(1, k);
    DOUBLES_EQUAL(0.0, algo::squared_distance(d0, d1), 0.0);
    differing += algo::squared_distance(d0, sim.object_descriptor(2, k)) > 0.5f ? 1 : 0;
    // The same place on the object: back in each object's own frame.
    double p[2][3];
    for (std::size_t o = 0; o < 2; ++o) {
      double pw[3];
      sim.object_feature(o, k, pw, nullptr);
      const ObjectSpec& spec = w.objects[o];
      const algo::Pose2 pose{spec.x_mm, spec.y_mm, spec.yaw_rad};
      to_robot(pose, pw, p[o]);
    }
    DOUBLES_EQUAL(p[0][0], p[1][0], 1e-9);
    DOUBLES_EQUAL(p[0][1], p[1][1], 1e-9);
    DOUBLES_EQUAL(p[0][2], p[1][2], 1e-9);
  }
  CHECK(differing >= 38);  // another seed: unrelated descriptors
  // Out-of-range queries give zeros, not a crash.
  double pw[3] = {1, 1, 1}, nw[3] = {1, 1, 1};
  sim.object_feature(0, 40, pw, nw);
  sim.object_feature(9, 0, pw, nw);
  DOUBLES_EQUAL(0.0, pw[0] + nw[0], 0.0);
  DOUBLES_EQUAL(0.0, algo::squared_distance(sim.object_descriptor(0, -1), algo::Descriptor()), 0.0);
}

TEST(SimCamera, ClutterLiesOnWallsAndBelongsToNoObject) {
  World w = quiet_world();
  w.camera.clutter_per_m = 10.0;
  w.obstacles.push_back(Obstacle{"wall", rect(3000, -5000, 3100, 10000), 2500.0});
  const Simulator sim(w);
  // 30.2 m of perimeter at 10 per metre.
  CHECK(sim.clutter_feature_count() > 270 && sim.clutter_feature_count() < 334);
  algo::Rng rng(1);
  std::vector<FeatureTruth> truth;
  const std::vector<algo::Feature> fs = sim.observe_features(kRobot, rng, &truth);
  CHECK(fs.size() > 10);
  for (std::size_t i = 0; i < fs.size(); ++i) {
    LONGS_EQUAL(-1, truth[i].object);
    DOUBLES_EQUAL(2000.0, fs[i].position_mm.x_mm, 1e-2);  // on the face towards the robot
  }
}

TEST(SimCamera, ObserveFillsTheObservationAndReportsOverflow) {
  const Simulator home(builtin_home());
  algo::Rng a(4), b(4);
  std::vector<FeatureTruth> truth;
  CHECK(home.observe(home.world().nodes[2].pose, a, &g_obs, &truth) == Status::kOk);
  const std::vector<algo::Feature> fs = home.observe_features(home.world().nodes[2].pose, b);
  LONGS_EQUAL(fs.size(), g_obs.features.size());
  LONGS_EQUAL(fs.size(), truth.size());
  CHECK(g_obs.scan_mm.size() > 700);
  CHECK(home.observe(home.world().nodes[2].pose, a, nullptr) == Status::kInvalidArgument);

  // Ten 256-feature panels all around: more than the 2048 scene features that fit.
  World w = quiet_world();
  for (int k = 0; k < 10; ++k) {
    const double t = algo::deg_to_rad(36.0 * k);
    w.objects.push_back(panel(1000.0 + 2000.0 * std::cos(t), 2500.0 + 2000.0 * std::sin(t), 36.0 * k + 180.0,
                              static_cast<int>(algo::kMaxFeaturesPerObject), 1));
  }
  const Simulator crowded(w);
  CHECK(crowded.observe(kRobot, a, &g_obs, &truth) == Status::kCapacityExceeded);
  LONGS_EQUAL(algo::kMaxSceneFeatures, g_obs.features.size());
  LONGS_EQUAL(algo::kMaxSceneFeatures, truth.size());
  CHECK(g_obs.features.overflow_count() > 0);
}
