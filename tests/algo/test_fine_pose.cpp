#include "hybridloc/algo/fine_pose.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

// ---------------------------------------------------------------------------
// A small simulated world: closed rooms far apart (world frame, mm), ray-cast
// by two 180° lasers merged into one 360° scan, as on the robot.
struct Segment {
  double x0, y0, x1, y1;
};
struct Disc {
  double x, y, r;
};

constexpr std::size_t kWorldSegments = 64;
constexpr std::size_t kWorldDiscs = 4;

struct World {
  Segment seg[kWorldSegments];
  std::size_t segments = 0;
  Disc disc[kWorldDiscs];
  std::size_t discs = 0;

  void wall(double x0, double y0, double x1, double y1) { seg[segments++] = Segment{x0, y0, x1, y1}; }
  void box(double x0, double y0, double x1, double y1) {
    wall(x0, y0, x1, y0);
    wall(x1, y0, x1, y1);
    wall(x1, y1, x0, y1);
    wall(x0, y1, x0, y0);
  }
  // Distance along the ray from (ox, oy) in direction a to the first surface, or infinity.
  double cast(double ox, double oy, double a) const {
    const double dx = std::cos(a), dy = std::sin(a);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < segments; ++i) {
      const Segment& s = seg[i];
      const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
      const double den = dx * ey - dy * ex;
      if (std::fabs(den) < 1e-12) continue;
      const double wx = s.x0 - ox, wy = s.y0 - oy;
      const double t = (wx * ey - wy * ex) / den;
      const double u = (wx * dy - wy * dx) / den;
      if (t > 1e-6 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    for (std::size_t i = 0; i < discs; ++i) {
      const double fx = ox - disc[i].x, fy = oy - disc[i].y;
      const double b = fx * dx + fy * dy, c = fx * fx + fy * fy - disc[i].r * disc[i].r;
      const double disc2 = b * b - c;
      if (disc2 < 0.0) continue;
      const double t = -b - std::sqrt(disc2);
      if (t > 1e-6 && t < best) best = t;
    }
    return best;
  }
};

constexpr double kRangeNoiseMm = 10.0;
constexpr double kMaxRangeMm = 10000.0;
constexpr int kBeamsPerLaser = 361;  // 0.5° over 180°

// Two lasers 150 mm ahead (facing forward) and behind (facing back) the robot centre.
// Returns the merged scan in {R}; `spurious` is the fraction of returns replaced by a
// random shorter range (dust, glass).
std::size_t simulate_scan(const World& w, const Pose2& robot_in_world, double spurious, Rng& rng,
                          Point2* out) {
  std::size_t n = 0;
  for (int l = 0; l < 2; ++l) {
    const Pose2 mount{l == 0 ? 150.0 : -150.0, 0.0, l == 0 ? 0.0 : kPi};
    const Pose2 laser = compose(robot_in_world, mount);
    for (int b = 0; b < kBeamsPerLaser; ++b) {
      const double a = -kPi / 2 + kPi * b / (kBeamsPerLaser - 1);
      double r = w.cast(laser.x_mm, laser.y_mm, laser.theta_rad + a);
      if (!(r < kMaxRangeMm)) continue;  // max-range readings are dropped
      if (rng.uniform() < spurious) {
        r *= rng.uniform();
      } else {
        r += kRangeNoiseMm * rng.normal();
      }
      out[n++] =
          transform(mount, Point2{static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
    }
  }
  return n;
}

// Four places: an L-shaped room, two rectangular rooms with the same walls (A and B, only
// their furniture differs) and a corridor. Node poses in the world frame.
enum NodeId : std::uint16_t { kNodeL = 0, kNodeA = 1, kNodeB = 2, kNodeC = 3, kNodeCount = 4 };
const Pose2 kNodePose[kNodeCount] = {
    {1800.0, 2000.0, 0.3}, {22500.0, 2000.0, 0.5}, {42500.0, 2000.0, 0.5}, {4000.0, 21000.0, -0.7}};

World make_world() {
  World w;
  // L-shaped room with three boxes.
  w.wall(0, 0, 6000, 0);
  w.wall(6000, 0, 6000, 3000);
  w.wall(6000, 3000, 3000, 3000);
  w.wall(3000, 3000, 3000, 5000);
  w.wall(3000, 5000, 0, 5000);
  w.wall(0, 5000, 0, 0);
  w.box(700, 700, 1500, 1300);
  w.box(4300, 1800, 5000, 2400);
  w.box(1000, 3800, 1600, 4300);
  // Room A: 5 m x 4 m, a sofa and a cabinet.
  w.box(20000, 0, 25000, 4000);
  w.box(20500, 500, 21300, 1100);
  w.box(23500, 2800, 24300, 3400);
  // Room B: the same walls and sofa; a small table instead of the cabinet.
  w.box(40000, 0, 45000, 4000);
  w.box(40500, 500, 41300, 1100);
  w.box(42000, 3000, 42400, 3400);
  // Corridor 8 m x 2 m with two boxes.
  w.box(0, 20000, 8000, 22000);
  w.box(1500, 20300, 2000, 20800);
  w.box(5000, 21400, 5600, 21800);
  return w;
}

// Static storage: a Map is megabytes, the estimator and snapshots hundreds of KB.
Map g_map;
FinePoseEstimator g_estimator;
ParticleSnapshot g_snapshots[4];
Point2 g_scan[2 * kBeamsPerLaser];
std::size_t g_scan_size = 0;

void build_map() {
  static bool built = false;
  if (built) return;
  const World w = make_world();
  Rng rng(2024);
  static Point2 layout[2 * kBeamsPerLaser];
  g_map.clear();
  const char* names[kNodeCount] = {"L", "A", "B", "C"};
  for (std::uint16_t k = 0; k < kNodeCount; ++k) {
    const std::size_t n = simulate_scan(w, kNodePose[k], 0.0, rng, layout);
    CHECK(g_map.add_node(names[k], Span<const Point2>(layout, n)) == Status::kOk);
  }
  CHECK(g_map.finalize() == Status::kOk);
  built = true;
}

// The robot at `robot_in_world` with people around it; returns its true pose in `node`'s frame.
Pose2 observe(const Pose2& robot_in_world, std::uint16_t node, std::uint64_t seed) {
  World w = make_world();
  // Two people (not in the map) 1.2 m and 2 m away.
  const double a0 = robot_in_world.theta_rad + 0.8, a1 = robot_in_world.theta_rad - 2.0;
  w.disc[w.discs++] =
      Disc{robot_in_world.x_mm + 1200.0 * std::cos(a0), robot_in_world.y_mm + 1200.0 * std::sin(a0), 200.0};
  w.disc[w.discs++] =
      Disc{robot_in_world.x_mm + 2000.0 * std::cos(a1), robot_in_world.y_mm + 2000.0 * std::sin(a1), 200.0};
  Rng rng(seed);
  g_scan_size = simulate_scan(w, robot_in_world, 0.01, rng, g_scan);
  return compose(inverse(kNodePose[node]), robot_in_world);
}

Span<const Point2> scan() {
  return Span<const Point2>(g_scan, g_scan_size);
}

Pose2 offset(const Pose2& p, double dx_mm, double dy_mm, double dtheta_deg) {
  return Pose2{p.x_mm + dx_mm, p.y_mm + dy_mm, wrap_angle_rad(p.theta_rad + deg_to_rad(dtheta_deg))};
}

double angle_error_deg(const Pose2& a, const Pose2& b) {
  return std::fabs(rad_to_deg(wrap_angle_rad(a.theta_rad - b.theta_rad)));
}

FinePoseConfig config_for(FineVariant v, std::uint64_t seed = 1) {
  FinePoseConfig c;
  c.variant = v;
  c.seed = seed;
  return c;
}

// Robot poses (world frame) in the rooms of L, A and C, clear of the furniture.
const Pose2 kRobotInL{2600.0, 1500.0, 1.9};
const Pose2 kRobotInA{23100.0, 1600.0, -2.4};
const Pose2 kRobotInC{3300.0, 21300.0, 0.2};

// Table 1-like seeds: the true node A, the look-alike room B at the aliased pose, and two
// unrelated nodes at arbitrary poses.
void table_one_seeds(const Pose2& truth, FineSeed* seeds) {
  seeds[0] = FineSeed{kNodeL, Pose2{-500.0, 800.0, 1.0}};
  seeds[1] = FineSeed{kNodeA, offset(truth, 120.0, -90.0, 4.0)};
  seeds[2] = FineSeed{kNodeB, offset(truth, -60.0, 100.0, -3.0)};  // same walls, other furniture
  seeds[3] = FineSeed{kNodeC, Pose2{1200.0, -300.0, -2.5}};
}

// Eq. 11 on a snapshot: every sample in one node, mean distance to the mean position.
bool satisfies_eq11(const ParticleSnapshot& snap, double threshold_mm) {
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < snap.count; ++i) {
    if (snap.particles[i].node != snap.particles[0].node) return false;
    mx += snap.particles[i].x_mm;
    my += snap.particles[i].y_mm;
  }
  mx /= snap.count;
  my /= snap.count;
  double d = 0.0;
  for (std::size_t i = 0; i < snap.count; ++i)
    d += std::hypot(snap.particles[i].x_mm - mx, snap.particles[i].y_mm - my);
  return d / snap.count < threshold_mm;
}

}  // namespace

TEST_GROUP(FinePose){void setup() override{build_map();
}
}
;

TEST(FinePose, DefaultRecoversTruePoseFromCoarsePose) {
  struct Case {
    Pose2 robot;
    std::uint16_t node;
    double dx, dy, dth;
  };
  const Case cases[] = {{kRobotInL, kNodeL, 120.0, -90.0, 4.0},
                        {kRobotInA, kNodeA, -100.0, 110.0, -5.0},
                        {kRobotInC, kNodeC, 140.0, 50.0, 3.0}};
  for (const Case& c : cases) {
    const Pose2 truth = observe(c.robot, c.node, 11);
    const FineSeed seed{c.node, offset(truth, c.dx, c.dy, c.dth)};
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(),
                               config_for(FineVariant::kDefault), Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    LONGS_EQUAL(c.node, r.node);
    DOUBLES_EQUAL(truth.x_mm, r.pose.x_mm, 10.0);
    DOUBLES_EQUAL(truth.y_mm, r.pose.y_mm, 10.0);
    CHECK(angle_error_deg(truth, r.pose) <= 0.3);
    CHECK(r.converged);
  }
}

TEST(FinePose, PaperRecoversTruePoseWithinItsAccuracy) {
  // The paper reports a median of about 30 mm / 3.7°; with a 100 mm grid and a
  // simulated scan it does better. Tolerance: 60 mm / 2°.
  const Pose2 truth = observe(kRobotInA, kNodeA, 12);
  const FineSeed seed{kNodeA, offset(truth, 120.0, -90.0, 4.0)};
  FinePoseResult r;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(), config_for(FineVariant::kPaper),
                             Span<ParticleSnapshot>(), &r) == Status::kOk);
  LONGS_EQUAL(kNodeA, r.node);
  DOUBLES_EQUAL(truth.x_mm, r.pose.x_mm, 60.0);
  DOUBLES_EQUAL(truth.y_mm, r.pose.y_mm, 60.0);
  CHECK(angle_error_deg(truth, r.pose) <= 2.0);
  // kPaper has no refinement: the pose is the filter's eq. 12 estimate.
  DOUBLES_EQUAL(r.filter_pose.x_mm, r.pose.x_mm, 1e-9);
}

TEST(FinePose, DefaultPicksTheTrueNodeAmongLookAlikes) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 13);
  FineSeed seeds[4];
  table_one_seeds(truth, seeds);
  for (std::uint64_t s = 1; s <= 5; ++s) {
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(),
                               config_for(FineVariant::kDefault, s), Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    LONGS_EQUAL(kNodeA, r.node);
    DOUBLES_EQUAL(truth.x_mm, r.pose.x_mm, 10.0);
    DOUBLES_EQUAL(truth.y_mm, r.pose.y_mm, 10.0);
    CHECK(angle_error_deg(truth, r.pose) <= 0.3);
    CHECK(r.converged);
    CHECK(r.node_weight_share > 0.99f);
  }
}

TEST(FinePose, PaperPicksTheTrueNodeAmongUnrelatedRooms) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 14);
  FineSeed seeds[4];
  table_one_seeds(truth, seeds);
  const FineSeed unrelated[3] = {seeds[0], seeds[1], seeds[3]};  // L, A, C
  int right = 0;
  for (std::uint64_t s = 1; s <= 10; ++s) {
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(unrelated, 3), scan(),
                               config_for(FineVariant::kPaper, s), Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    if (r.node == kNodeA) ++right;
  }
  CHECK(right >= 9);  // measured 39 of 40 seeds
  // With the look-alike room B in the race, kPaper's 1 m / 50° initial clouds make the choice
  // between A and B close to a coin flip (measured 24 of 40 for A); it never picks L or C.
  for (std::uint64_t s = 1; s <= 5; ++s) {
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(),
                               config_for(FineVariant::kPaper, s), Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    CHECK(r.node == kNodeA || r.node == kNodeB);
  }
}

TEST(FinePose, ConvergedMeansEquationElevenHolds) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 15);
  const FineSeed seed{kNodeA, offset(truth, 100.0, 100.0, 5.0)};
  int paper_converged = 0;
  for (std::uint64_t s = 1; s <= 5; ++s) {
    for (FineVariant v : {FineVariant::kPaper, FineVariant::kDefault}) {
      const FinePoseConfig c = config_for(v, s);
      const double threshold = v == FineVariant::kPaper ? c.d_threshold_mm : c.default_d_threshold_mm;
      FinePoseResult r;
      CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(), c,
                                 Span<ParticleSnapshot>(g_snapshots, 1), &r) == Status::kOk);
      LONGS_EQUAL(r.iterations, g_snapshots[0].iteration);
      CHECK(r.iterations >= 1);
      CHECK(r.iterations <= c.max_iterations);
      CHECK(r.confidence > 0.6f);
      CHECK(r.confidence <= 1.0f);
      if (r.converged) {
        CHECK(satisfies_eq11(g_snapshots[0], threshold));
        CHECK(r.iterations < c.max_iterations);
      } else {
        CHECK_FALSE(satisfies_eq11(g_snapshots[0], threshold));
      }
      if (v == FineVariant::kDefault) CHECK(r.converged);  // a clean case
      if (v == FineVariant::kPaper && r.converged) ++paper_converged;
      if (v == FineVariant::kPaper && !r.converged) LONGS_EQUAL(c.max_iterations, r.iterations);
    }
  }
  // kPaper's fixed 100 mm proposal noise keeps the eq. 11 spread near 125 mm: it converges
  // in about half of the runs (docs/fine_pose.md).
  CHECK(paper_converged >= 2);
}

TEST(FinePose, StopsAtMaxIterationsWithAnEstimate) {
  const Pose2 truth = observe(kRobotInL, kNodeL, 15);
  const FineSeed seed{kNodeL, offset(truth, 100.0, 100.0, 5.0)};
  for (FineVariant v : {FineVariant::kPaper, FineVariant::kDefault}) {
    FinePoseConfig c = config_for(v);
    c.max_iterations = 1;  // one SIR step cannot shrink the initial cloud below the eq. 11 radius
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(), c, Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    CHECK_FALSE(r.converged);
    LONGS_EQUAL(1, r.iterations);
    LONGS_EQUAL(kNodeL, r.node);
    CHECK(is_finite(r.pose));
    CHECK(std::hypot(r.pose.x_mm - truth.x_mm, r.pose.y_mm - truth.y_mm) < 1000.0);
  }
  FinePoseConfig c = config_for(FineVariant::kDefault);
  c.max_iterations = 0;
  FinePoseResult r;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(), c, Span<ParticleSnapshot>(),
                             &r) == Status::kInvalidArgument);
  // Beyond the documented maximum the estimate is refused up front, not run for minutes.
  c.max_iterations = static_cast<std::uint16_t>(kMaxFineIterations + 1);
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&seed, 1), scan(), c, Span<ParticleSnapshot>(),
                             &r) == Status::kInvalidArgument);
}

TEST(FinePose, SameSeedGivesTheSameResult) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 16);
  FineSeed seeds[4];
  table_one_seeds(truth, seeds);
  for (FineVariant v : {FineVariant::kPaper, FineVariant::kDefault}) {
    FinePoseResult a, b, c;
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(), config_for(v, 42),
                               Span<ParticleSnapshot>(), &a) == Status::kOk);
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(), config_for(v, 43),
                               Span<ParticleSnapshot>(), &c) == Status::kOk);
    CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(), config_for(v, 42),
                               Span<ParticleSnapshot>(), &b) == Status::kOk);
    LONGS_EQUAL(a.node, b.node);
    LONGS_EQUAL(a.iterations, b.iterations);
    CHECK(a.pose.x_mm == b.pose.x_mm && a.pose.y_mm == b.pose.y_mm && a.pose.theta_rad == b.pose.theta_rad);
    CHECK(a.confidence == b.confidence);
    // Another seed draws other samples.
    CHECK(a.filter_pose.x_mm != c.filter_pose.x_mm || a.filter_pose.y_mm != c.filter_pose.y_mm);
  }
}

TEST(FinePose, BadInputGivesItsError) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 17);
  const FineSeed good{kNodeA, truth};
  const Span<const FineSeed> one(&good, 1);
  const FinePoseConfig c = config_for(FineVariant::kDefault);
  FinePoseResult r;
  const Span<ParticleSnapshot> none;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(), scan(), c, none, &r) == Status::kNoCandidates);
  const FineSeed bad_node{kNodeCount, truth};
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&bad_node, 1), scan(), c, none, &r) ==
        Status::kOutOfRange);
  CHECK(g_estimator.estimate(g_map, one, Span<const Point2>(), c, none, &r) == Status::kEmptyInput);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Point2 nan_scan[3] = {{1000.0f, 0.0f}, {nan, 0.0f}, {0.0f, 1000.0f}};
  CHECK(g_estimator.estimate(g_map, one, Span<const Point2>(nan_scan, 3), c, none, &r) ==
        Status::kNonFiniteInput);
  const FineSeed nan_seed{kNodeA, Pose2{0.0, std::numeric_limits<double>::quiet_NaN(), 0.0}};
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&nan_seed, 1), scan(), c, none, &r) ==
        Status::kNonFiniteInput);
  FinePoseConfig zero = c;
  zero.samples = 0;
  CHECK(g_estimator.estimate(g_map, one, scan(), zero, none, &r) == Status::kInvalidArgument);
  FinePoseConfig many = c;
  many.samples = kMaxParticles + 1;
  CHECK(g_estimator.estimate(g_map, one, scan(), many, none, &r) == Status::kInvalidArgument);
  static Point2 long_scan[kMaxScanPoints + 1];
  for (Point2& p : long_scan) p = Point2{1000.0f, 0.0f};
  CHECK(g_estimator.estimate(g_map, one, Span<const Point2>(long_scan, kMaxScanPoints + 1), c, none, &r) ==
        Status::kCapacityExceeded);
  CHECK(g_estimator.estimate(g_map, one, scan(), c, none, nullptr) == Status::kInvalidArgument);
  // Absurd spreads are refused up front (a 1e9 rad θ noise once made the angle wrap loop forever,
  // a 1e300 mm x noise overflowed the float samples into an infinite pose).
  for (FineVariant v : {FineVariant::kPaper, FineVariant::kDefault}) {
    FinePoseConfig huge = config_for(v);
    huge.e_theta_rad = 1e9;
    CHECK(g_estimator.estimate(g_map, one, scan(), huge, none, &r) == Status::kInvalidArgument);
    huge = config_for(v);
    huge.e_x_mm = 1e300;
    CHECK(g_estimator.estimate(g_map, one, scan(), huge, none, &r) == Status::kInvalidArgument);
  }
  static Map unfinalized;
  unfinalized.clear();
  CHECK(unfinalized.add_node("n", scan()) == Status::kOk);
  CHECK(g_estimator.estimate(unfinalized, one, scan(), c, none, &r) == Status::kMapNotFinalized);
  // The estimator still works after all the refusals.
  CHECK(g_estimator.estimate(g_map, one, scan(), c, none, &r) == Status::kOk);
  LONGS_EQUAL(kNodeA, r.node);
}

TEST(FinePose, SnapshotsKeepTheFirstIterationsAndEndWithTheLast) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 18);
  FineSeed seeds[3] = {{kNodeL, Pose2{0.0, 0.0, 0.0}},
                       {kNodeA, offset(truth, 100.0, 0.0, 3.0)},
                       {kNodeC, Pose2{500.0, 0.0, 1.0}}};
  FinePoseConfig c = config_for(FineVariant::kPaper);
  FinePoseResult r;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 3), scan(), c,
                             Span<ParticleSnapshot>(g_snapshots, 3), &r) == Status::kOk);
  CHECK(r.iterations >= 3);  // more iterations than slots
  LONGS_EQUAL(3, r.snapshots_written);
  LONGS_EQUAL(0, g_snapshots[0].iteration);
  LONGS_EQUAL(1, g_snapshots[1].iteration);
  LONGS_EQUAL(r.iterations, g_snapshots[2].iteration);
  LONGS_EQUAL(c.samples, g_snapshots[0].count);
  // Iteration 0: 200 samples split evenly, the first seeds take the remainder (67, 67, 66).
  int per_node[kNodeCount] = {};
  float weight_sum = 0.0f;
  for (std::size_t i = 0; i < g_snapshots[0].count; ++i) {
    ++per_node[g_snapshots[0].particles[i].node];
    weight_sum += g_snapshots[0].particles[i].weight;
  }
  LONGS_EQUAL(67, per_node[kNodeL]);
  LONGS_EQUAL(67, per_node[kNodeA]);
  LONGS_EQUAL(66, per_node[kNodeC]);
  DOUBLES_EQUAL(1.0, weight_sum, 1e-4);
  // The final snapshot is the set the estimate came from: converged into node A.
  if (r.converged) {
    for (std::size_t i = 0; i < g_snapshots[2].count; ++i)
      LONGS_EQUAL(kNodeA, g_snapshots[2].particles[i].node);
  }

  // Room for every iteration: one slot each, nothing more.
  c.variant = FineVariant::kDefault;
  g_snapshots[3].iteration = 999;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 3), scan(), c,
                             Span<ParticleSnapshot>(g_snapshots, 4), &r) == Status::kOk);
  if (r.iterations + 1 <= 4) {
    LONGS_EQUAL(r.iterations + 1, r.snapshots_written);
  } else {
    LONGS_EQUAL(4, r.snapshots_written);
    LONGS_EQUAL(r.iterations, g_snapshots[3].iteration);
  }
  // A single slot ends up holding the final iteration.
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 3), scan(), c,
                             Span<ParticleSnapshot>(g_snapshots, 1), &r) == Status::kOk);
  LONGS_EQUAL(1, r.snapshots_written);
  LONGS_EQUAL(r.iterations, g_snapshots[0].iteration);
}

TEST(FinePose, PaperWeightsMatchEquationEightByHand) {
  // N = {10, 5, 0}: ω = {2/3, 1/3, 0}, ω_max = 2/3, G = K / ω_max = 7.5 for K = 5:
  // exp(-G (ω_max - ω)) = {1, exp(-2.5), exp(-5)}, then normalized.
  const std::uint32_t counts[3] = {10, 5, 0};
  float w[3];
  CHECK(paper_weights(Span<const std::uint32_t>(counts, 3), 5.0, Span<float>(w, 3)) == Status::kOk);
  const double sum = 1.0 + std::exp(-2.5) + std::exp(-5.0);
  DOUBLES_EQUAL(1.0 / sum, w[0], 1e-6);
  DOUBLES_EQUAL(std::exp(-2.5) / sum, w[1], 1e-6);
  DOUBLES_EQUAL(std::exp(-5.0) / sum, w[2], 1e-6);
  // No overlap anywhere: uniform.
  const std::uint32_t zeros[4] = {0, 0, 0, 0};
  float u[4];
  CHECK(paper_weights(Span<const std::uint32_t>(zeros, 4), 5.0, Span<float>(u, 4)) == Status::kOk);
  for (float x : u) DOUBLES_EQUAL(0.25, x, 1e-7);
  CHECK(paper_weights(Span<const std::uint32_t>(counts, 3), 0.0, Span<float>(w, 3)) ==
        Status::kInvalidArgument);
  CHECK(paper_weights(Span<const std::uint32_t>(counts, 3), 5.0, Span<float>(w, 2)) ==
        Status::kInvalidArgument);
  CHECK(paper_weights(Span<const std::uint32_t>(), 5.0, Span<float>()) == Status::kEmptyInput);
}

TEST(FinePose, OverlapCountsEachOccupiedCellOnce) {
  // Layout: three points, in cells (10, 0), (10, 0) and (20, 0) (100 mm cells around x = 1 m, 2 m).
  static Map tiny;
  tiny.clear();
  const Point2 layout[3] = {{1010.0f, 10.0f}, {1090.0f, 90.0f}, {2050.0f, 50.0f}};
  CHECK(tiny.add_node("t", Span<const Point2>(layout, 3)) == Status::kOk);
  CHECK(tiny.finalize() == Status::kOk);
  // Robot points: four in the first occupied cell, one in the second, one in free space.
  const Point2 robot[6] = {{1020.0f, 20.0f}, {1030.0f, 40.0f}, {1080.0f, 70.0f},
                           {1050.0f, 50.0f}, {2010.0f, 10.0f}, {3000.0f, 500.0f}};
  Result<std::uint32_t> n = g_estimator.overlap_count(tiny, 0, Span<const Point2>(robot, 6), Pose2{});
  CHECK(n.ok());
  LONGS_EQUAL(2, n.value());
  // Shifted by one cell along x, only the point that lands in (20, 0) overlaps.
  n = g_estimator.overlap_count(tiny, 0, Span<const Point2>(robot, 6), Pose2{100.0, 0.0, 0.0});
  LONGS_EQUAL(0, n.value());
  n = g_estimator.overlap_count(tiny, 0, Span<const Point2>(robot, 6), Pose2{1000.0, 0.0, 0.0});
  LONGS_EQUAL(1, n.value());  // the four points move to cell (20, 0)
  CHECK(g_estimator.overlap_count(tiny, 3, Span<const Point2>(robot, 6), Pose2{}).status() ==
        Status::kOutOfRange);
}

TEST(FinePose, ConfidenceIsHighAtTheRightPlaceAndLowElsewhere) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 19);
  const FineSeed right_seed{kNodeA, offset(truth, 100.0, -100.0, 4.0)};
  FinePoseResult right;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&right_seed, 1), scan(),
                             config_for(FineVariant::kDefault), Span<ParticleSnapshot>(),
                             &right) == Status::kOk);
  CHECK(right.confidence > 0.7f);  // people and spurious returns are the missing part
  CHECK(right.confidence <= 1.0f);
  observe(kRobotInC, kNodeC, 19);                           // the robot is in the corridor...
  const FineSeed wrong_seed{kNodeA, Pose2{0.0, 0.0, 0.0}};  // ...but only room A is a candidate
  FinePoseResult wrong;
  CHECK(g_estimator.estimate(g_map, Span<const FineSeed>(&wrong_seed, 1), scan(),
                             config_for(FineVariant::kDefault), Span<ParticleSnapshot>(),
                             &wrong) == Status::kOk);
  CHECK(wrong.confidence < 0.5f);  // measured 0.34: straight walls fit straight walls
  CHECK(wrong.confidence >= 0.0f);
}

TEST(FinePose, EstimateAllocatesNothing) {
  const Pose2 truth = observe(kRobotInA, kNodeA, 20);
  FineSeed seeds[4];
  table_one_seeds(truth, seeds);
  for (FineVariant v : {FineVariant::kPaper, FineVariant::kDefault}) {
    FinePoseResult r;
    test::HeapGuard guard;
    const Status s = g_estimator.estimate(g_map, Span<const FineSeed>(seeds, 4), scan(), config_for(v),
                                          Span<ParticleSnapshot>(g_snapshots, 2), &r);
    LONGS_EQUAL(0, guard.stop());
    CHECK(s == Status::kOk);
  }
}

namespace {

// One open room, 12 m x 4 m with furniture, mapped twice from two node points 250 mm apart (two
// visits, frames turned by 69 deg) joined by an arc: both layouts fit the robot alike, one place.
World make_open_room() {
  World w;
  w.box(0, 0, 12000, 4000);
  w.box(800, 600, 1600, 1200);
  w.box(5200, 2800, 6000, 3400);
  w.box(9800, 500, 10400, 1300);
  w.box(7000, 1800, 7400, 2200);
  return w;
}

const Pose2 kNodeP{2500.0, 2000.0, 0.0};
const Pose2 kNodeQ{2700.0, 2150.0, 1.2};
Map g_room;

void build_room() {
  static bool built = false;
  if (built) return;
  const World w = make_open_room();
  Rng rng(77);
  static Point2 layout[2 * kBeamsPerLaser];
  g_room.clear();
  std::size_t n = simulate_scan(w, kNodeP, 0.0, rng, layout);
  CHECK(g_room.add_node("P", Span<const Point2>(layout, n)) == Status::kOk);
  n = simulate_scan(w, kNodeQ, 0.0, rng, layout);
  CHECK(g_room.add_node("Q", Span<const Point2>(layout, n)) == Status::kOk);
  CHECK(g_room.add_edge(0, 1, compose(inverse(kNodeP), kNodeQ)) == Status::kOk);
  CHECK(g_room.finalize() == Status::kOk);
  built = true;
}

}  // namespace

TEST(FinePose, SamplesOfTwoNodesAtOnePlaceConvergeAsOnePlace) {
  // Seeded in both nodes at the robot's place (each in its own frame): with one_place the samples
  // converge at that place whichever node they are weighed in; without it (eq. 11 as printed), two
  // layouts that fit alike keep each other alive and the filter stops unconverged.
  build_room();
  const Pose2 robot{6200.0, 1500.0, 0.7};
  Rng rng(5);
  g_scan_size = simulate_scan(make_open_room(), robot, 0.01, rng, g_scan);
  const Pose2 in_p = compose(inverse(kNodeP), robot), in_q = compose(inverse(kNodeQ), robot);
  const FineSeed seeds[2] = {FineSeed{0, offset(in_p, 80.0, -60.0, 3.0)},
                             FineSeed{1, offset(in_q, -70.0, 90.0, -3.0)}};
  int converged_with = 0, converged_without = 0;
  double worst_mm = 0.0, worst_deg = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    FinePoseConfig c = config_for(FineVariant::kDefault, seed);
    FinePoseResult r;
    CHECK(g_estimator.estimate(g_room, Span<const FineSeed>(seeds, 2), scan(), c, Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    converged_with += r.converged ? 1 : 0;
    const Pose2 truth = r.node == 0 ? in_p : in_q;
    worst_mm = std::fmax(worst_mm, std::hypot(r.pose.x_mm - truth.x_mm, r.pose.y_mm - truth.y_mm));
    worst_deg = std::fmax(worst_deg, angle_error_deg(r.pose, truth));
    c.one_place = false;
    CHECK(g_estimator.estimate(g_room, Span<const FineSeed>(seeds, 2), scan(), c, Span<ParticleSnapshot>(),
                               &r) == Status::kOk);
    converged_without += r.converged ? 1 : 0;
  }
  std::printf("\none place: converged %d of 10 with, %d without; worst %.1f mm, %.2f deg\n", converged_with,
              converged_without, worst_mm, worst_deg);
  // Measured: 10 of 10 with (worst 8.1 mm, 0.10 deg), 1 of 10 without.
  LONGS_EQUAL(10, converged_with);
  CHECK(converged_without <= 3);
  CHECK(worst_mm < 15.0);
  CHECK(worst_deg < 0.5);
}
