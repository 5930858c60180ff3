// End to end in simulation: the home world, its map built with the noisy
// sensors, and the Localizer at random free places.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

algo::Map g_map;
algo::Localizer g_localizer;
algo::Observation g_obs;
algo::LocalizationResult g_result;
bool g_map_built = false;
// Built before main(): CppUTest's leak detector would count a lazily built simulator.
const sim::Simulator g_home(sim::builtin_home());

const sim::Simulator& home() {
  const sim::Simulator& s = g_home;
  if (!g_map_built) {
    sim::MapBuildOptions mo;
    mo.seed = 1;
    CHECK(sim::build_map(s, mo, &g_map) == Status::kOk);
    g_map_built = true;
  }
  return s;
}

Pose2 random_free(const sim::Simulator& s, Rng& rng) {
  Pose2 p;
  std::string error;
  CHECK_TEXT(sim::random_free_pose(s, rng, &p, &error), error.c_str());
  return p;
}

// Error of the estimate in the true node's frame.
void check_localized(const sim::Simulator& s, const Pose2& truth, double tol_mm, double tol_deg) {
  const int true_node = s.region_of(sim::Vec2{truth.x_mm, truth.y_mm});
  LONGS_EQUAL(true_node, g_result.node);
  const Pose2 truth_in_node =
      compose(inverse(s.world().nodes[static_cast<std::size_t>(true_node)].pose), truth);
  DOUBLES_EQUAL(truth_in_node.x_mm, g_result.pose.x_mm, tol_mm);
  DOUBLES_EQUAL(truth_in_node.y_mm, g_result.pose.y_mm, tol_mm);
  DOUBLES_EQUAL(0.0, rad_to_deg(wrap_angle_rad(g_result.pose.theta_rad - truth_in_node.theta_rad)), tol_deg);
}

}  // namespace

TEST_GROUP(LocalizationE2E){};

TEST(LocalizationE2E, DefaultVariantLocalizesAtRandomPlacesOfTheHome) {
  const sim::Simulator& s = home();
  Rng pick(2024);
  LocalizerConfig cfg;
  for (int i = 0; i < 8; ++i) {
    const Pose2 truth = random_free(s, pick);
    Rng r(500 + static_cast<std::uint64_t>(i));
    CHECK(s.observe(truth, r, &g_obs) == Status::kOk);
    cfg.fine.seed = static_cast<std::uint64_t>(i) + 1;
    CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
    // Experiment 3 achieves a median of <= 15 mm / 0.5 deg; single places get a wide margin.
    check_localized(s, truth, 60.0, 1.5);
  }
}

TEST(LocalizationE2E, PaperVariantLandsNearTheTruthInSomeNode) {
  // As printed, the paper picks the node the samples converge into; in the open-plan
  // home that may be a neighbour of the labelled one, so judge the pose in the world.
  const sim::Simulator& s = home();
  Rng pick(77);
  LocalizerConfig cfg;
  cfg.fine.variant = FineVariant::kPaper;
  CHECK(set_step(&cfg, "region_handoff", false));
  int near = 0;
  for (int i = 0; i < 6; ++i) {
    const Pose2 truth = random_free(s, pick);
    Rng r(900 + static_cast<std::uint64_t>(i));
    CHECK(s.observe(truth, r, &g_obs) == Status::kOk);
    if (g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) != Status::kOk) continue;
    const Pose2 est = compose(s.world().nodes[g_result.node].pose, g_result.pose);
    const double d = std::hypot(est.x_mm - truth.x_mm, est.y_mm - truth.y_mm);
    const double dth = std::fabs(rad_to_deg(wrap_angle_rad(est.theta_rad - truth.theta_rad)));
    near += (d < 100.0 && dth < 3.0) ? 1 : 0;
  }
  CHECK(near >= 5);
}

TEST(LocalizationE2E, WithPeopleAndOneObjectLeftTheNodeIsStillFound) {
  const sim::Simulator& s0 = home();
  sim::Simulator s(s0.world());
  Rng pick(4242);
  const Pose2 truth = random_free(s, pick);
  // Three people around the robot.
  std::vector<sim::PersonSpec> people;
  for (int k = 0; k < 40 && people.size() < 3; ++k) {
    const double a = pick.uniform(-kPi, kPi), d = pick.uniform(800, 1400);
    sim::PersonSpec p;
    p.x_mm = truth.x_mm + d * std::cos(a);
    p.y_mm = truth.y_mm + d * std::sin(a);
    if (s.is_free(sim::Vec2{p.x_mm, p.y_mm}, 300)) people.push_back(p);
  }
  s.set_people(people);
  // Remove every object except the nearest visible one of the true node.
  Rng r(31);
  CHECK(s.observe(truth, r, &g_obs) == Status::kOk);
  LocalizerConfig cfg;
  static RecognitionResult rr;
  CHECK(g_localizer.recognize(g_map, g_obs, cfg, &rr) == Status::kOk);
  CHECK(rr.recognized_labels.size() >= 1);
  const std::string keep = rr.recognized_labels[0].text;
  for (std::size_t k = 0; k < s.world().objects.size(); ++k) {
    if (s.world().objects[k].label != keep) s.set_object_present(k, false);
  }
  Rng r2(32);
  CHECK(s.observe(truth, r2, &g_obs) == Status::kOk);
  CHECK(g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(), &g_result) == Status::kOk);
  LONGS_EQUAL(1, g_result.recognized.size());
  check_localized(s, truth, 60.0, 1.5);
}

TEST(LocalizationE2E, LocalizingASimulatedSceneAllocatesNothing) {
  const sim::Simulator& s = home();
  Rng pick(5);
  const Pose2 truth = random_free(s, pick);
  Rng r(6);
  CHECK(s.observe(truth, r, &g_obs) == Status::kOk);
  LocalizerConfig cfg;
  static ParticleSnapshot snaps[8];
  test::HeapGuard guard;
  const Status st = g_localizer.localize(g_map, g_obs, cfg, Span<ParticleSnapshot>(snaps, 8), &g_result);
  const std::size_t allocations = guard.stop();
  CHECK(st == Status::kOk);
  LONGS_EQUAL(0, allocations);
}
