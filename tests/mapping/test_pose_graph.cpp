// The least-squares pose graph (mapping/src/pose_graph.h): a square walk whose every step turns a
// little too far is closed by one loop closure; a wrong closure is rejected by the robust step and
// the poses are the true ones; a chain without closures gives the chained steps exactly.
#include <cmath>
#include <cstddef>
#include <vector>

#include "../../mapping/src/pose_graph.h"
#include "hybridloc/algo/geometry.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping::detail;

namespace {

// A 4 m square walked anticlockwise in 1 m steps from (0, 0) heading east: 16 poses, a quarter turn
// after every 4th step; pose 16 is pose 0 again.
constexpr std::size_t kSquarePoses = 16;

std::vector<algo::Pose2> square_truth() {
  std::vector<algo::Pose2> t(kSquarePoses);
  for (std::size_t k = 1; k < kSquarePoses; ++k) {
    const bool turn = k % 4 == 0;
    t[k] = algo::compose(t[k - 1], algo::Pose2{1000.0, 0.0, turn ? algo::kPi / 2.0 : 0.0});
  }
  return t;
}

PoseGraphLink link_between(const std::vector<algo::Pose2>& truth, std::size_t a, std::size_t b,
                           bool may_drop) {
  PoseGraphLink l;
  l.a = a;
  l.b = b;
  l.b_in_a = algo::compose(algo::inverse(truth[a]), truth[b]);
  l.set_sigmas(20.0, algo::deg_to_rad(0.5));
  l.may_drop = may_drop;
  return l;
}

// The walk's steps (exact, or each turned `drift_deg` too far) and the closure from the last pose to
// the first (exact).
std::vector<PoseGraphLink> square_links(const std::vector<algo::Pose2>& truth, double drift_deg) {
  std::vector<PoseGraphLink> links;
  for (std::size_t k = 1; k < kSquarePoses; ++k) {
    PoseGraphLink l = link_between(truth, k - 1, k, false);
    l.b_in_a.theta_rad += algo::deg_to_rad(drift_deg);
    links.push_back(l);
  }
  const std::vector<algo::Pose2> closed = {truth[kSquarePoses - 1], truth[0]};
  PoseGraphLink closure = link_between(closed, 0, 1, true);
  closure.a = kSquarePoses - 1;
  closure.b = 0;
  links.push_back(closure);
  return links;
}

std::vector<algo::Pose2> chained(const std::vector<PoseGraphLink>& links, std::size_t n) {
  std::vector<algo::Pose2> p(n);
  for (const PoseGraphLink& l : links) {
    if (l.b == l.a + 1) p[l.b] = algo::compose(p[l.a], l.b_in_a);
  }
  return p;
}

double distance_mm(const algo::Pose2& a, const algo::Pose2& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}
double turn_deg(const algo::Pose2& a, const algo::Pose2& b) {
  return algo::rad_to_deg(std::fabs(algo::wrap_angle_rad(a.theta_rad - b.theta_rad)));
}

}  // namespace

TEST_GROUP(PoseGraph){};

// 1° too far every step: the chain's last pose ends 15° and 605 mm off; closed, the corners lie within
// 50 mm and 0.7° of the truth (measured: 45.4 mm and 0.59°, the drift spread over the loop).
TEST(PoseGraph, ASquareLoopWithDriftIsClosed) {
  const std::vector<algo::Pose2> truth = square_truth();
  const std::vector<PoseGraphLink> links = square_links(truth, 1.0);
  const std::vector<algo::Pose2> start = chained(links, kSquarePoses);
  CHECK(distance_mm(start[kSquarePoses - 1], truth[kSquarePoses - 1]) > 500.0);
  PoseGraphStats stats;
  std::vector<char> dropped;
  const std::vector<algo::Pose2> x =
      optimize_pose_graph(start, links, 0, PoseGraphOptions{}, &stats, &dropped);
  CHECK_EQUAL(0u, stats.dropped);
  CHECK(stats.cost_after < 0.1 * stats.cost_before);
  double worst_mm = 0.0, worst_deg = 0.0;
  for (std::size_t corner = 0; corner < kSquarePoses; corner += 4) {
    worst_mm = std::fmax(worst_mm, distance_mm(x[corner], truth[corner]));
    worst_deg = std::fmax(worst_deg, turn_deg(x[corner], truth[corner]));
  }
  DOUBLES_EQUAL(0.0, distance_mm(x[0], truth[0]), 1e-9);  // the fixed pose
  CHECK(worst_mm < 50.0);
  CHECK(worst_deg < 0.7);
}

// A closure 1 m and 20° off the truth (the matcher locked onto another wall) beside the right one:
// dropped, and the poses are the truth.
TEST(PoseGraph, AWrongClosureIsRejected) {
  const std::vector<algo::Pose2> truth = square_truth();
  std::vector<PoseGraphLink> links = square_links(truth, 0.0);
  PoseGraphLink wrong = link_between(truth, 2, 9, true);
  wrong.b_in_a = algo::compose(wrong.b_in_a, algo::Pose2{1000.0, 0.0, algo::deg_to_rad(20.0)});
  links.push_back(wrong);
  std::vector<algo::Pose2> start = chained(links, kSquarePoses);
  for (algo::Pose2& p : start) p.theta_rad += algo::deg_to_rad(1.0);  // a guess off the answer
  start[0] = truth[0];
  PoseGraphStats stats;
  std::vector<char> dropped;
  const std::vector<algo::Pose2> x =
      optimize_pose_graph(start, links, 0, PoseGraphOptions{}, &stats, &dropped);
  CHECK_EQUAL(1u, stats.dropped);
  CHECK_EQUAL(1, dropped.back());
  CHECK_EQUAL(0, dropped[kSquarePoses - 1]);  // the right closure is kept
  for (std::size_t k = 0; k < kSquarePoses; ++k) {
    CHECK(distance_mm(x[k], truth[k]) < 1e-3);
    CHECK(turn_deg(x[k], truth[k]) < 1e-5);
  }
}

// Without a loop nothing disagrees: the chained steps, whatever their σ.
TEST(PoseGraph, AChainWithoutClosuresGivesTheChainedPoses) {
  std::vector<PoseGraphLink> links;
  for (std::size_t k = 1; k < 12; ++k) {
    PoseGraphLink l;
    l.a = k - 1;
    l.b = k;
    l.b_in_a = algo::Pose2{300.0 + 40.0 * static_cast<double>(k), -25.0 * static_cast<double>(k % 3),
                           algo::deg_to_rad(7.0 * static_cast<double>(k % 5) - 12.0)};
    l.set_sigmas(k % 2 == 0 ? 20.0 : 200.0, algo::deg_to_rad(k % 2 == 0 ? 0.5 : 8.0));
    links.push_back(l);
  }
  const std::vector<algo::Pose2> want = chained(links, 12);
  std::vector<algo::Pose2> start(12);  // all at the origin: far from the answer
  PoseGraphStats stats;
  const std::vector<algo::Pose2> x = optimize_pose_graph(start, links, 0, PoseGraphOptions{}, &stats);
  for (std::size_t k = 0; k < 12; ++k) {
    CHECK(distance_mm(x[k], want[k]) < 1e-6);
    CHECK(turn_deg(x[k], want[k]) < 1e-8);
  }
}
