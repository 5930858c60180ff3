// Tracker (tracker.h): a known walk in a synthetic room with the mapper's drifting odometry stays
// within a few centimetres; a kidnapping into another room is `lost` within kTrackLostScans scans; a
// walk through two node regions is handed over through the arc; no heap.
#include "hybridloc/algo/tracker.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"
#include "support/synthetic_scene.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

Map g_map;  // megabytes: static storage
Observation g_obs;
Tracker g_tracker;
StaticVector<Point2, kMaxScanPoints> g_scan;

// The odometry step of the true step a -> b with the noise of the simulator's mapper walk
// (host_sim MapperWalkOptions: σ_xy = 0.02 d + 2 mm, σ_θ = 0.3° + 1°/m d + 0.02 |Δθ|).
Pose2 noisy_step(const Pose2& a, const Pose2& b, Rng& rng) {
  const Pose2 step = compose(inverse(a), b);
  const double d = std::hypot(step.x_mm, step.y_mm);
  const double s_xy = 0.02 * d + 2.0;
  const double s_th = deg_to_rad(0.3) + d * deg_to_rad(1.0) / 1000.0 + 0.02 * std::fabs(step.theta_rad);
  return Pose2{step.x_mm + rng.normal(0.0, s_xy), step.y_mm + rng.normal(0.0, s_xy),
               wrap_angle_rad(step.theta_rad + rng.normal(0.0, s_th))};
}

double error_mm(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}
double error_deg(const Pose2& a, const Pose2& b) {
  return std::fabs(rad_to_deg(wrap_angle_rad(a.theta_rad - b.theta_rad)));
}

struct WalkErrors {
  double max_mm = 0.0;
  double max_deg = 0.0;
  double travelled_mm = 0.0;
  float min_fit = 1.0f;
  int updates = 0;
  bool always_tracking = true;
};

// Drives room `node` of the synthetic map from `truth` to `to` in steps of step_mm, facing the way
// it goes (the turn in the first step), one tracker update a step.
void drive(int node, Pose2* truth, const Point2& to, double step_mm, Rng& rng, WalkErrors* e) {
  const double heading = std::atan2(to.y_mm - truth->y_mm, to.x_mm - truth->x_mm);
  const double length = std::hypot(to.x_mm - truth->x_mm, to.y_mm - truth->y_mm);
  const int steps = static_cast<int>(std::ceil(length / step_mm));
  const Pose2 from = *truth;
  for (int k = 1; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    const Pose2 next{from.x_mm + f * (to.x_mm - from.x_mm), from.y_mm + f * (to.y_mm - from.y_mm), heading};
    const Pose2 motion = noisy_step(*truth, next, rng);
    e->travelled_mm += std::hypot(next.x_mm - truth->x_mm, next.y_mm - truth->y_mm);
    *truth = next;
    test::make_synthetic_observation(g_map, node, *truth, rng.next_u64(), 0, &g_obs);
    TrackResult r;
    CHECK(g_tracker.update(g_map, motion, g_obs.scan_mm.span(), &r) == Status::kOk);
    ++e->updates;
    e->always_tracking = e->always_tracking && r.status == TrackStatus::kTracking;
    e->max_mm = std::fmax(e->max_mm, error_mm(r.pose, *truth));
    e->max_deg = std::fmax(e->max_deg, error_deg(r.pose, *truth));
    e->min_fit = r.fit < e->min_fit ? r.fit : e->min_fit;
  }
}

// Laps of room 0 (5 x 4 m, a box in one corner), at least 500 mm from the walls and the box.
const Point2 kLap[] = {{2200.0f, -800.0f}, {2200.0f, 900.0f}, {-1200.0f, 1800.0f}, {-1300.0f, -900.0f}};

}  // namespace

TEST_GROUP(Tracker){void setup() override{CHECK(test::build_synthetic_map(&g_map, 3) == Status::kOk);
g_tracker.reset();
}
}
;

TEST(Tracker, UpdatesNeedAStartedTrackerAndGoodInput) {
  TrackResult r;
  const Point2 p{1000.0f, 0.0f};
  CHECK(g_tracker.update(g_map, Pose2{}, Span<const Point2>(&p, 1), &r) == Status::kInvalidArgument);
  CHECK(g_tracker.start(g_map, 7, Pose2{}) == Status::kOutOfRange);
  CHECK(g_tracker.start(g_map, 0, Pose2{NAN, 0.0, 0.0}) == Status::kNonFiniteInput);
  CHECK(g_tracker.start(g_map, 0, Pose2{}) == Status::kOk);
  CHECK(g_tracker.update(g_map, Pose2{}, Span<const Point2>(), &r) == Status::kEmptyInput);
  CHECK(g_tracker.update(g_map, Pose2{NAN, 0.0, 0.0}, Span<const Point2>(&p, 1), &r) ==
        Status::kNonFiniteInput);
  CHECK(g_tracker.update(g_map, Pose2{6000.0, 0.0, 0.0}, Span<const Point2>(&p, 1), &r) ==
        Status::kOutOfRange);
  CHECK(g_tracker.status() == TrackStatus::kTracking);
  STRCMP_EQUAL("tracking", track_status_name(g_tracker.status()));
}

TEST(Tracker, AKnownWalkWithDriftingOdometryStaysWithinCentimetres) {
  Rng rng(21);
  Pose2 truth{-1300.0, -900.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, truth) == Status::kOk);
  WalkErrors e;
  for (int lap = 0; lap < 3; ++lap) {
    for (const Point2& to : kLap) drive(0, &truth, to, 200.0, rng, &e);
  }
  std::printf("\ntracker walk: %.1f m, %d updates, max error %.2f mm %.3f deg, min fit %.3f\n",
              e.travelled_mm / 1000.0, e.updates, e.max_mm, e.max_deg, static_cast<double>(e.min_fit));
  CHECK(e.travelled_mm > 30000.0);
  CHECK(e.always_tracking);
  // Measured: 34.3 m, 177 updates, at most 10.0 mm and 0.14 deg, fit at least 0.975.
  CHECK_TEXT(e.max_mm < 20.0, "position error over the walk");
  CHECK_TEXT(e.max_deg < 0.3, "heading error over the walk");
  CHECK(e.min_fit > 0.9f);
}

TEST(Tracker, OdometryAloneDriftsWhereTheTrackerDoesNot) {
  // The same walk dead-reckoned: the odometry's drift is far beyond the tracker's error (the match
  // does the work, not the odometry).
  Rng rng(21);
  Pose2 truth{-1300.0, -900.0, 0.0}, dead = truth;
  for (int lap = 0; lap < 3; ++lap) {
    for (const Point2& to : kLap) {
      const double heading = std::atan2(to.y_mm - truth.y_mm, to.x_mm - truth.x_mm);
      const double length = std::hypot(to.x_mm - truth.x_mm, to.y_mm - truth.y_mm);
      const int steps = static_cast<int>(std::ceil(length / 200.0));
      const Pose2 from = truth;
      for (int k = 1; k <= steps; ++k) {
        const double f = static_cast<double>(k) / steps;
        const Pose2 next{from.x_mm + f * (to.x_mm - from.x_mm), from.y_mm + f * (to.y_mm - from.y_mm),
                         heading};
        dead = compose(dead, noisy_step(truth, next, rng));
        (void)rng.next_u64();  // the scan's seed in drive()
        truth = next;
      }
    }
  }
  CHECK(error_mm(dead, truth) > 100.0 || error_deg(dead, truth) > 2.0);
}

TEST(Tracker, AKidnappingIsLostWithinTheLostScans) {
  Rng rng(5);
  Pose2 truth{-1300.0, -900.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, truth) == Status::kOk);
  WalkErrors e;
  drive(0, &truth, kLap[0], 200.0, rng, &e);
  CHECK(e.always_tracking);
  // Carried into room 1 (another layout) while the odometry reports standing still.
  const Pose2 carried{500.0, 300.0, 2.0};
  int lost_after = 0;
  for (int k = 1; k <= 5 && lost_after == 0; ++k) {
    test::make_synthetic_observation(g_map, 1, carried, rng.next_u64(), 0, &g_obs);
    TrackResult r;
    CHECK(g_tracker.update(g_map, Pose2{}, g_obs.scan_mm.span(), &r) == Status::kOk);
    if (r.status == TrackStatus::kLost) lost_after = k;
    CHECK(r.fit < kTrackLostFit);
  }
  LONGS_EQUAL(kTrackLostScans, lost_after);
  TrackResult r;
  CHECK(g_tracker.update(g_map, Pose2{}, g_obs.scan_mm.span(), &r) == Status::kInvalidArgument);
}

TEST(Tracker, AShortBlockedViewIsNotLost) {
  // Fewer collapsed scans than kTrackLostScans (a person in front of the laser) keep tracking by the
  // odometry, and the next good scan resets the count.
  Rng rng(9);
  Pose2 truth{-1300.0, -900.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, truth) == Status::kOk);
  WalkErrors e;
  drive(0, &truth, kLap[0], 200.0, rng, &e);
  Point2 near_points[90];
  for (int i = 0; i < 90; ++i) {
    const double a = deg_to_rad(-45.0 + i);
    near_points[i] = Point2{static_cast<float>(300.0 * std::cos(a)), static_cast<float>(300.0 * std::sin(a))};
  }
  TrackResult r;
  for (int k = 0; k + 1 < kTrackLostScans; ++k) {
    CHECK(g_tracker.update(g_map, Pose2{}, Span<const Point2>(near_points, 90), &r) == Status::kOk);
    CHECK(r.status == TrackStatus::kTracking);
    LONGS_EQUAL(k + 1, r.collapsed_scans);
  }
  drive(0, &truth, kLap[1], 200.0, rng, &e);
  CHECK(e.always_tracking);
  CHECK(e.max_mm < 20.0);
}

TEST(Tracker, AnUpdateAllocatesNothing) {
  Rng rng(2);
  const Pose2 truth{0.0, 0.0, 0.5};
  CHECK(g_tracker.start(g_map, 0, truth) == Status::kOk);
  test::make_synthetic_observation(g_map, 0, truth, 11, 0, &g_obs);
  TrackResult r;
  test::HeapGuard guard;
  const Status s = g_tracker.update(g_map, Pose2{}, g_obs.scan_mm.span(), &r);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
  CHECK(r.covariance.valid);
  CHECK(r.covariance.values[0] > 0.0 && r.covariance.values[0] < 100.0);
  (void)rng;
}

namespace {

// One 10 x 4 m room seen from two node points 5 m apart: node 0 at (2500, 2000), node 1 at (7500,
// 2000) turned by 90°; node 0 stands for the left half, node 1 for the right half.
double cast_box(double ox, double oy, double a) {
  const double dx = std::cos(a), dy = std::sin(a);
  double best = 1e12;
  if (std::fabs(dx) > 1e-12) {
    for (double x : {0.0, 10000.0}) {
      const double t = (x - ox) / dx;
      if (t > 0.0 && t < best) best = t;
    }
  }
  if (std::fabs(dy) > 1e-12) {
    for (double y : {0.0, 4000.0}) {
      const double t = (y - oy) / dy;
      if (t > 0.0 && t < best) best = t;
    }
  }
  return best;
}

void scan_box(const Pose2& robot_in_world, Rng& rng) {
  g_scan.clear();
  for (int i = 0; i < 720; ++i) {
    const double a = deg_to_rad(-180.0 + 0.5 * i);
    const double r = cast_box(robot_in_world.x_mm, robot_in_world.y_mm, robot_in_world.theta_rad + a) +
                     rng.normal(0.0, 10.0);
    if (r > 8000.0) continue;
    (void)g_scan.push_back(Point2{static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
  }
}

const Pose2 kNodeInWorld[2] = {{2500.0, 2000.0, 0.0}, {7500.0, 2000.0, kPi / 2}};

void build_two_node_map() {
  g_map.clear();
  Rng rng(4);
  for (int n = 0; n < 2; ++n) {
    scan_box(kNodeInWorld[n], rng);
    CHECK(g_map.add_node(n == 0 ? "left" : "right", g_scan.span()) == Status::kOk);
    // The half of the room in the node's frame.
    const double x0 = n == 0 ? 0.0 : 5000.0;
    Point2 region[4];
    const double corners[4][2] = {{x0, 0.0}, {x0 + 5000.0, 0.0}, {x0 + 5000.0, 4000.0}, {x0, 4000.0}};
    for (int k = 0; k < 4; ++k) {
      const Point2 w{static_cast<float>(corners[k][0]), static_cast<float>(corners[k][1])};
      region[k] = transform(inverse(kNodeInWorld[n]), w);
    }
    CHECK(g_map.set_node_region(static_cast<std::uint16_t>(n), Span<const Point2>(region, 4)) == Status::kOk);
  }
  CHECK(g_map.add_edge(0, 1, compose(inverse(kNodeInWorld[0]), kNodeInWorld[1])) == Status::kOk);
  CHECK(g_map.finalize() == Status::kOk);
}

}  // namespace

TEST(Tracker, AWalkThroughTwoRegionsIsHandedOverThroughTheArc) {
  build_two_node_map();
  Rng rng(8);
  Pose2 truth{1500.0, 1500.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, compose(inverse(kNodeInWorld[0]), truth)) == Status::kOk);
  int handed = 0;
  double max_mm = 0.0;
  for (int k = 1; k <= 35; ++k) {
    const Pose2 next{1500.0 + 200.0 * k, 1500.0 + 10.0 * k, 0.05};
    const Pose2 motion = noisy_step(truth, next, rng);
    truth = next;
    scan_box(truth, rng);
    TrackResult r;
    CHECK(g_tracker.update(g_map, motion, g_scan.span(), &r) == Status::kOk);
    CHECK(r.status == TrackStatus::kTracking);
    handed += r.node_changed ? 1 : 0;
    const Pose2 in_world = compose(kNodeInWorld[r.node], r.pose);
    max_mm = std::fmax(max_mm, error_mm(in_world, truth));
  }
  LONGS_EQUAL(1, handed);
  LONGS_EQUAL(1, g_tracker.node());
  CHECK(max_mm < 20.0);  // measured 7.5 mm
}

TEST(Tracker, ALookAlikeKidnappingIsLostByTheJump) {
  // Rooms 0 and 2 have the same layout: carried from room 0 into room 2, 400 mm from where the
  // odometry puts it, the scan fits room 0's layout 400 mm away as well as it fitted before. The match
  // would jump farther than the odometry errs: not taken, and lost after kTrackLostScans such scans.
  Rng rng(13);
  Pose2 truth{-1300.0, -900.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, truth) == Status::kOk);
  WalkErrors e;
  drive(0, &truth, kLap[0], 200.0, rng, &e);
  CHECK(e.always_tracking);
  const Pose2 twin{truth.x_mm - 400.0, truth.y_mm + 100.0, truth.theta_rad};
  int lost_after = 0;
  for (int k = 1; k <= 5 && lost_after == 0; ++k) {
    test::make_synthetic_observation(g_map, 2, twin, rng.next_u64(), 0, &g_obs);
    TrackResult r;
    CHECK(g_tracker.update(g_map, Pose2{}, g_obs.scan_mm.span(), &r) == Status::kOk);
    CHECK(r.jumped);
    CHECK(r.correction_mm > 350.0f && r.correction_mm < 450.0f);
    CHECK(r.fit > kTrackLostFit);  // the layout explains the scan: only the jump tells
    if (r.status == TrackStatus::kLost) lost_after = k;
  }
  LONGS_EQUAL(kTrackLostScans, lost_after);
}

namespace {

// A 100 mm thick panel stands in the 10 x 4 m room: [4000, 6000] x [1950, 2050] (world frame).
double cast_panel(double ox, double oy, double a) {
  const double dx = std::cos(a), dy = std::sin(a);
  double t_in = -1e12, t_out = 1e12;
  const double lo[2] = {4000.0, 1950.0}, hi[2] = {6000.0, 2050.0}, o[2] = {ox, oy}, d[2] = {dx, dy};
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return 1e12;
      continue;
    }
    double t0 = (lo[k] - o[k]) / d[k], t1 = (hi[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::fmax(t_in, t0);
    t_out = std::fmin(t_out, t1);
  }
  return t_in <= t_out && t_in > 0.0 ? t_in : 1e12;
}

void scan_panel_room(const Pose2& robot_in_world, Rng& rng) {
  g_scan.clear();
  for (int i = 0; i < 720; ++i) {
    const double a = deg_to_rad(-180.0 + 0.5 * i) + robot_in_world.theta_rad;
    const double r = std::fmin(cast_box(robot_in_world.x_mm, robot_in_world.y_mm, a),
                               cast_panel(robot_in_world.x_mm, robot_in_world.y_mm, a)) +
                     rng.normal(0.0, 10.0);
    if (r > 8000.0) continue;
    const double b = a - robot_in_world.theta_rad;
    (void)g_scan.push_back(Point2{static_cast<float>(r * std::cos(b)), static_cast<float>(r * std::sin(b))});
  }
}

// Drives along the far side of the panel (the node point saw its near face) and returns the worst
// error.
double behind_the_panel(bool same_face) {
  g_map.clear();
  Rng rng(6);
  const Pose2 node_in_world{5000.0, 1000.0, 0.0};
  scan_panel_room(node_in_world, rng);
  CHECK(g_map.add_node("panel", g_scan.span()) == Status::kOk);
  CHECK(g_map.finalize() == Status::kOk);
  TrackConfig config;
  config.same_face = same_face;
  Pose2 truth{4200.0, 2700.0, 0.0};
  CHECK(g_tracker.start(g_map, 0, compose(inverse(node_in_world), truth), config) == Status::kOk);
  double worst = 0.0;
  for (int k = 1; k <= 8; ++k) {
    const Pose2 next{4200.0 + 200.0 * k, 2700.0, 0.0};
    const Pose2 motion = noisy_step(truth, next, rng);
    truth = next;
    scan_panel_room(truth, rng);
    TrackResult r;
    CHECK(g_tracker.update(g_map, motion, g_scan.span(), &r) == Status::kOk);
    worst = std::fmax(worst, error_mm(compose(node_in_world, r.pose), truth));
  }
  return worst;
}

}  // namespace

TEST(Tracker, TheFarFaceOfAPanelDoesNotPullThePose) {
  // Behind a panel the node point saw from the other side, the scan sees its far face 100 mm from the
  // near face in the layout: paired with it (without the face rule) it pulls the pose toward the
  // panel.
  const double with_rule = behind_the_panel(true);
  const double without_rule = behind_the_panel(false);
  std::printf("\ntracker behind a panel: worst error %.1f mm with the face rule, %.1f mm without\n",
              with_rule, without_rule);
  CHECK(with_rule < 20.0);
  CHECK(without_rule > 2.0 * with_rule);
}
