#include "hybridloc/algo/look_again.h"

#include <cmath>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

// Two rooms with one layout where the robot starts, told apart only behind a partition: a 7 x 4 m
// room (node frame x -1500 .. 5500, y -3550 .. 450; the node point and the start at the origin), a
// partition at x 2500 .. 2600 up to y -450 (the opening is y -450 .. 450), and in room "boxed" a
// 2.5 x 2.5 m block behind it (x 3000 .. 5500, y -3550 .. -1050), out of sight from the start. Room
// "plain" has no block. Each node's layout is scanned from the start and from (4000, 0).
struct Rect {
  double x0, y0, x1, y1;
};
const Rect kRoom{-1500, -3550, 5500, 450};
const Rect kPartition{2500, -3550, 2600, -450};
const Rect kBlock{3000, -3550, 5500, -1050};
const Pose2 kStart{0.0, 0.0, 0.0};
const Pose2 kSecondViewpoint{4000.0, 0.0, 0.0};

void edge_hits(const Rect& r, double ox, double oy, double dx, double dy, double* best) {
  const double xs[2] = {r.x0, r.x1}, ys[2] = {r.y0, r.y1};
  for (double x : xs) {
    if (std::fabs(dx) < 1e-12) continue;
    const double t = (x - ox) / dx, y = oy + t * dy;
    if (t > 1e-6 && y >= r.y0 && y <= r.y1 && t < *best) *best = t;
  }
  for (double y : ys) {
    if (std::fabs(dy) < 1e-12) continue;
    const double t = (y - oy) / dy, x = ox + t * dx;
    if (t > 1e-6 && x >= r.x0 && x <= r.x1 && t < *best) *best = t;
  }
}

// A 360-ray scan (σ 10 mm) from `pose` in the room, appended in the robot frame (or in the node
// frame with `node_frame`, for the map's layout).
void scan(bool boxed, const Pose2& pose, Rng& rng, bool node_frame, VectorRef<Point2>& out) {
  for (int i = 0; i < 360; ++i) {
    const double a_local = deg_to_rad(-180.0 + i);
    const double a = pose.theta_rad + a_local;
    double t = 1e12;
    edge_hits(kRoom, pose.x_mm, pose.y_mm, std::cos(a), std::sin(a), &t);
    edge_hits(kPartition, pose.x_mm, pose.y_mm, std::cos(a), std::sin(a), &t);
    if (boxed) edge_hits(kBlock, pose.x_mm, pose.y_mm, std::cos(a), std::sin(a), &t);
    t += rng.normal(0.0, 10.0);
    const Point2 robot{static_cast<float>(t * std::cos(a_local)), static_cast<float>(t * std::sin(a_local))};
    (void)out.push_back(node_frame ? transform(pose, robot) : robot);
  }
}

Map g_map;
Localizer g_localizer;
LookAgain g_look;
Observation g_obs;
LocalizationResult g_result;
ParticleSnapshot g_final[1];
LookReport g_report;

void observe(bool boxed, const Pose2& pose, std::uint64_t seed) {
  Rng rng(seed);
  g_obs.features.clear();
  g_obs.scan_mm.clear();
  scan(boxed, pose, rng, false, g_obs.scan_mm);
}

Status build_map() {
  g_map.clear();
  Rng rng(5);
  static StaticVector<Point2, kMaxScanPoints> layout;
  const char* names[2] = {"boxed", "plain"};
  for (int n = 0; n < 2; ++n) {
    layout.clear();
    scan(n == 0, kStart, rng, true, layout);
    scan(n == 0, kSecondViewpoint, rng, true, layout);
    HL_TRY(g_map.add_node(names[n], layout.span()));
  }
  return g_map.finalize();
}

// The first look from kStart in room "boxed" (laser alone): ambiguous, and kept.
void first_look(const LocalizerConfig& cfg) {
  observe(true, kStart, 21);
  CHECK(g_localizer.localize_laser_only(g_map, g_obs, cfg, Span<ParticleSnapshot>(g_final), &g_result) ==
        Status::kOk);
  const PlaceAnswer a = classify_answer(Status::kOk, g_result);
  CHECK(a == PlaceAnswer::kAmbiguous);
  CHECK(g_look.keep(g_map, g_result, a, &g_final[0], false));
}

}  // namespace

TEST_GROUP(LookAgain){void setup() override{CHECK(build_map() == Status::kOk);
g_look.drop();
}
}
;

TEST(LookAgain, TwoLookAlikePlacesAreToldApartAfterTheSuggestedMove) {
  LocalizerConfig cfg;
  first_look(cfg);
  LONGS_EQUAL(kMaxLooks, g_look.looks_left());
  bool both = false;
  for (const LookPlace& p : g_look.places()) both = both || p.node != g_result.node;
  CHECK(both);  // the other room is kept as a place
  // The suggestion: a free straight path behind the partition, where the expected scans differ.
  const SuggestedMotion m = g_look.suggest(g_map, g_result, g_obs.scan_mm.span(), 4000.0);
  CHECK(m.verdict == MotionVerdict::kSuggested);
  CHECK(m.has_other);
  CHECK(m.node_a != m.node_b);
  CHECK(m.differing_rays > m.differing_rays_now + 10);
  CHECK(m.distance_mm > 0.0 && m.distance_mm <= 4000.0 + 1e-6);
  // The robot drives it; the odometry is off by 40 mm and 1.5 degrees.
  const Pose2 truth = compose(kStart, m.motion);
  const Pose2 odometry{m.motion.x_mm + 30.0, m.motion.y_mm - 25.0, deg_to_rad(1.5)};
  observe(true, truth, 22);
  CHECK(g_look.look(g_map, g_obs, cfg, odometry, g_localizer, Span<ParticleSnapshot>(g_final), &g_result,
                    &g_report) == Status::kOk);
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kLocalized);
  STRCMP_EQUAL("boxed", g_map.node(g_result.node).name.text);
  DOUBLES_EQUAL(truth.x_mm, g_result.pose.x_mm, 50.0);
  DOUBLES_EQUAL(truth.y_mm, g_result.pose.y_mm, 50.0);
  DOUBLES_EQUAL(0.0, rad_to_deg(wrap_angle_rad(g_result.pose.theta_rad - truth.theta_rad)), 1.0);
  // The new view ruled the plain room out.
  LONGS_EQUAL(1, g_report.look);
  bool plain_ruled_out = false;
  for (const LookPlace& p : g_report.earlier) {
    if (p.node == 1) plain_ruled_out = plain_ruled_out || p.ruled_out;
    if (p.node == 0) CHECK_FALSE(p.ruled_out);
  }
  CHECK(plain_ruled_out);
  CHECK(g_report.ruled_out >= 1);
  // Localized: nothing is kept for another look.
  CHECK_FALSE(g_look.keep(g_map, g_result, PlaceAnswer::kLocalized, &g_final[0], true));
  CHECK(g_look.look(g_map, g_obs, cfg, odometry, g_localizer, Span<ParticleSnapshot>(g_final), &g_result,
                    &g_report) == Status::kNoCandidates);
}

TEST(LookAgain, WithoutAMoveThePlacesStayAlike) {
  // Another look from where the first one stood tells nothing apart: still ambiguous, nothing ruled out.
  LocalizerConfig cfg;
  first_look(cfg);
  observe(true, kStart, 23);
  CHECK(g_look.look(g_map, g_obs, cfg, Pose2{}, g_localizer, Span<ParticleSnapshot>(g_final), &g_result,
                    &g_report) == Status::kOk);
  CHECK(classify_answer(Status::kOk, g_result) == PlaceAnswer::kAmbiguous);
  LONGS_EQUAL(0, g_report.ruled_out);
}

TEST(LookAgain, TheLooksEndAtTheLimit) {
  LocalizerConfig cfg;
  first_look(cfg);
  for (std::uint8_t k = 0; k < kMaxLooks; ++k) {
    observe(true, kStart, 30 + k);
    CHECK(g_look.look(g_map, g_obs, cfg, Pose2{}, g_localizer, Span<ParticleSnapshot>(g_final), &g_result,
                      &g_report) == Status::kOk);
    const bool kept = g_look.keep(g_map, g_result, classify_answer(Status::kOk, g_result), &g_final[0], true);
    CHECK(kept == (k + 1 < kMaxLooks));
  }
  CHECK_FALSE(g_look.active());
  // A fresh answer starts the count again.
  first_look(cfg);
  LONGS_EQUAL(kMaxLooks, g_look.looks_left());
}

TEST(LookAgain, TheFilterFromGivenSamplesRefusesBadOnes) {
  observe(true, kStart, 25);
  static FinePoseEstimator fine;
  static Particle initial[kMaxParticles + 1];
  FinePoseConfig cfg;
  FinePoseResult r;
  const Span<const Point2> scan = g_obs.scan_mm.span();
  CHECK(fine.estimate_from(g_map, Span<const Particle>(), scan, cfg, Span<ParticleSnapshot>(), &r) ==
        Status::kNoCandidates);
  CHECK(fine.estimate_from(g_map, Span<const Particle>(initial, kMaxParticles + 1), scan, cfg,
                           Span<ParticleSnapshot>(), &r) == Status::kCapacityExceeded);
  // 100 samples around the truth in room "boxed", 100 at the same pose in "plain": the start's scan
  // cannot tell the rooms apart, but the samples gather at the pose.
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    initial[i].x_mm = static_cast<float>(rng.normal(0.0, 100.0));
    initial[i].y_mm = static_cast<float>(rng.normal(0.0, 100.0));
    initial[i].theta_rad = static_cast<float>(rng.normal(0.0, 0.05));
    initial[i].node = static_cast<std::uint8_t>(i % 2);
  }
  CHECK(fine.estimate_from(g_map, Span<const Particle>(initial, 200), scan, cfg, Span<ParticleSnapshot>(),
                           &r) == Status::kOk);
  DOUBLES_EQUAL(0.0, r.pose.x_mm, 30.0);
  DOUBLES_EQUAL(0.0, r.pose.y_mm, 30.0);
  initial[7].x_mm = NAN;
  CHECK(fine.estimate_from(g_map, Span<const Particle>(initial, 200), scan, cfg, Span<ParticleSnapshot>(),
                           &r) == Status::kNonFiniteInput);
  initial[7].x_mm = 2.0f * static_cast<float>(kMaxSeedOffsetMm);
  CHECK(fine.estimate_from(g_map, Span<const Particle>(initial, 200), scan, cfg, Span<ParticleSnapshot>(),
                           &r) == Status::kOutOfRange);
  initial[7].x_mm = 0.0f;
  initial[7].node = 9;  // not a node of the map
  CHECK(fine.estimate_from(g_map, Span<const Particle>(initial, 200), scan, cfg, Span<ParticleSnapshot>(),
                           &r) == Status::kOutOfRange);
}

TEST(LookAgain, AMotionBeyondTheLimitDropsTheState) {
  LocalizerConfig cfg;
  first_look(cfg);
  CHECK(g_look.look(g_map, g_obs, cfg, Pose2{kLookMaxMotionMm + 1.0, 0.0, 0.0}, g_localizer,
                    Span<ParticleSnapshot>(g_final), &g_result, &g_report) == Status::kOutOfRange);
  CHECK_FALSE(g_look.active());
}

TEST(LookAgain, ALookAllocatesNothing) {
  LocalizerConfig cfg;
  first_look(cfg);
  const SuggestedMotion m = g_look.suggest(g_map, g_result, g_obs.scan_mm.span(), 4000.0);
  observe(true, compose(kStart, m.motion), 24);
  test::HeapGuard guard;
  const SuggestedMotion again = g_look.suggest(g_map, g_result, g_obs.scan_mm.span(), 4000.0);
  const Status s = g_look.look(g_map, g_obs, cfg, m.motion, g_localizer, Span<ParticleSnapshot>(g_final),
                               &g_result, &g_report);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
  CHECK(again.verdict == MotionVerdict::kSuggested || again.verdict == MotionVerdict::kNewView);
}
