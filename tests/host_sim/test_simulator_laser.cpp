// The simulated lasers: exact ranges without noise, the configured noise and
// spurious returns, the mount, the range limit, and what blocks a beam.
#include <cmath>
#include <vector>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/simulator.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

Polygon rect(double x0, double y0, double x1, double y1) {
  return Polygon{{Vec2{x0, y0}, Vec2{x1, y0}, Vec2{x1, y1}, Vec2{x0, y1}}};
}

// One wall whose face is at x = 3000; the robot stands at (1000, 2500) facing it.
World wall_world(double noise_mm, double spurious) {
  World w;
  w.name = "wall";
  w.obstacles.push_back(Obstacle{"wall", rect(3000, -10000, 3100, 15000), 2500.0});
  LaserSpec l;
  l.mount = algo::Pose2{0, 0, 0};
  l.noise_sigma_mm = noise_mm;
  l.spurious_rate = spurious;
  w.lasers.push_back(l);
  return w;
}

const algo::Pose2 kFacingWall{1000.0, 2500.0, 0.0};

// The point of the beam straight ahead (y == 0), or nullptr.
const algo::Point2* straight_ahead(const std::vector<algo::Point2>& scan) {
  for (const algo::Point2& p : scan) {
    if (std::fabs(p.y_mm) < 1e-3f && p.x_mm > 0.0f) return &p;
  }
  return nullptr;
}

// Range error of each point of a scan against the wall at x = 3000 (laser at the robot centre).
void range_errors(const std::vector<algo::Point2>& scan, std::vector<double>* errors) {
  for (const algo::Point2& p : scan) {
    const double bearing = std::atan2(p.y_mm, p.x_mm);
    const double truth = 2000.0 / std::cos(bearing);
    errors->push_back(std::hypot(p.x_mm, p.y_mm) - truth);
  }
}

}  // namespace

TEST_GROUP(SimLaser){};

TEST(SimLaser, BeamAgainstAWallGivesItsDistanceExactly) {
  const Simulator sim(wall_world(0.0, 0.0));
  algo::Rng rng(1);
  const std::vector<algo::Point2> scan = sim.scan(kFacingWall, rng);
  const algo::Point2* ahead = straight_ahead(scan);
  CHECK(ahead != nullptr);
  DOUBLES_EQUAL(2000.0, ahead->x_mm, 1e-6);
  DOUBLES_EQUAL(0.0, ahead->y_mm, 1e-6);
  // Every other beam that reaches the wall within 8 m lands on its face.
  // (|bearing| <= acos(2000 / 8000) = 75.5 deg: 303 of the 361 beams.)
  LONGS_EQUAL(303, scan.size());
  for (const algo::Point2& p : scan) DOUBLES_EQUAL(2000.0, p.x_mm, 1e-3);  // float storage
}

TEST(SimLaser, PointsAreInTheRobotFrameThroughTheMount) {
  World w = wall_world(0.0, 0.0);
  w.lasers[0].mount = algo::Pose2{150.0, 0.0, 0.0};
  LaserSpec back = w.lasers[0];
  back.mount = algo::Pose2{-150.0, 0.0, algo::kPi};
  w.lasers.push_back(back);
  const Simulator sim(w);
  algo::Rng rng(1);
  // Facing the wall: the front laser sees it 2000 mm ahead of the robot centre.
  std::vector<algo::Point2> scan = sim.scan(kFacingWall, rng);
  const algo::Point2* ahead = straight_ahead(scan);
  CHECK(ahead != nullptr);
  DOUBLES_EQUAL(2000.0, ahead->x_mm, 1e-3);
  for (const algo::Point2& p : scan) CHECK(p.x_mm > 0.0f);  // the back laser sees nothing
  // Turned around: the back laser sees it 2000 mm behind.
  scan = sim.scan(algo::Pose2{1000.0, 2500.0, algo::kPi}, rng);
  CHECK_FALSE(scan.empty());
  for (const algo::Point2& p : scan) DOUBLES_EQUAL(-2000.0, p.x_mm, 1e-3);
}

TEST(SimLaser, NoReturnBeyondMaxRange) {
  World w = wall_world(0.0, 0.0);
  w.lasers[0].max_range_mm = 1999.0;
  const Simulator sim(w);
  algo::Rng rng(1);
  CHECK_TRUE(sim.scan(kFacingWall, rng).empty());
}

TEST(SimLaser, RangeNoiseHasTheConfiguredSigma) {
  const Simulator sim(wall_world(10.0, 0.0));
  algo::Rng rng(2);
  std::vector<double> errors;
  for (int i = 0; i < 100; ++i) range_errors(sim.scan(kFacingWall, rng), &errors);
  double sum = 0.0, sum2 = 0.0;
  for (double e : errors) {
    sum += e;
    sum2 += e * e;
  }
  const double n = static_cast<double>(errors.size());
  const double mean = sum / n;
  DOUBLES_EQUAL(0.0, mean, 0.3);
  DOUBLES_EQUAL(10.0, std::sqrt(sum2 / n - mean * mean), 0.3);
}

TEST(SimLaser, SpuriousReturnsAreOnePercentAndShort) {
  const Simulator sim(wall_world(10.0, 0.01));
  algo::Rng rng(3);
  std::vector<double> errors;
  for (int i = 0; i < 200; ++i) range_errors(sim.scan(kFacingWall, rng), &errors);
  int outliers = 0;
  for (double e : errors) {
    if (std::fabs(e) > 60.0) {  // 6 sigma: never plain noise
      ++outliers;
      CHECK(e < 0.0);  // uniform in (0, true range]
    }
  }
  // A spurious return falls within 60 mm of the truth with probability 60 / range (< 3 %).
  const double fraction = static_cast<double>(outliers) / static_cast<double>(errors.size());
  CHECK(fraction > 0.008 && fraction < 0.012);
}

TEST(SimLaser, PeopleBlockBeams) {
  World w = wall_world(0.0, 0.0);
  w.people.push_back(PersonSpec{2000.0, 2500.0, 200.0, 1750.0});
  Simulator sim(w);
  algo::Rng rng(1);
  const algo::Point2* ahead = nullptr;
  std::vector<algo::Point2> scan = sim.scan(kFacingWall, rng);
  ahead = straight_ahead(scan);
  CHECK(ahead != nullptr);
  DOUBLES_EQUAL(800.0, ahead->x_mm, 1e-3);  // the person's near side
  sim.set_people({});
  scan = sim.scan(kFacingWall, rng);
  ahead = straight_ahead(scan);
  CHECK(ahead != nullptr);
  DOUBLES_EQUAL(2000.0, ahead->x_mm, 1e-3);
}

TEST(SimLaser, ObstaclesLowerThanTheLaserAreInvisibleToIt) {
  World w = wall_world(0.0, 0.0);
  w.obstacles.push_back(Obstacle{"low", rect(1500, 2000, 1600, 3000), 250.0});  // laser at 300 mm
  algo::Rng rng(1);
  {
    const Simulator sim(w);
    const std::vector<algo::Point2> scan = sim.scan(kFacingWall, rng);
    DOUBLES_EQUAL(2000.0, straight_ahead(scan)->x_mm, 1e-3);
  }
  w.obstacles.back().height_mm = 400.0;
  const Simulator sim(w);
  const std::vector<algo::Point2> scan = sim.scan(kFacingWall, rng);
  DOUBLES_EQUAL(500.0, straight_ahead(scan)->x_mm, 1e-3);
}

TEST(SimLaser, SameSeedSameScan) {
  const Simulator sim(wall_world(10.0, 0.01));
  algo::Rng a(9), b(9);
  const std::vector<algo::Point2> sa = sim.scan(kFacingWall, a), sb = sim.scan(kFacingWall, b);
  LONGS_EQUAL(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    CHECK_EQUAL(sa[i].x_mm, sb[i].x_mm);
    CHECK_EQUAL(sa[i].y_mm, sb[i].y_mm);
  }
}

TEST(SimLaser, HomeScanMergesBothLasersAllAround) {
  const Simulator sim(builtin_home());
  algo::Rng rng(4);
  const std::vector<algo::Point2> scan = sim.scan(sim.world().nodes[0].pose, rng);
  CHECK(scan.size() >= 700 && scan.size() <= 722);
  int behind = 0, ahead = 0;
  for (const algo::Point2& p : scan) {
    behind += p.x_mm < -150.0f ? 1 : 0;
    ahead += p.x_mm > 150.0f ? 1 : 0;
  }
  CHECK(behind > 250 && ahead > 250);
}
