// The localizer's look around a weak answer (local_search.h): a room with a sofa seen from the node
// point on one side. Behind the sofa lies what the layout never saw (map_has_seen), unless a neighbour
// node saw it; the grid search finds the true pose from a start one sofa depth away, without heap.
#include "hybridloc/algo/local_search.h"

#include <cmath>
#include <vector>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/post_filter.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

Map g_map;  // megabytes: static storage
FinePoseEstimator g_scorer;
LocalPoseSearch g_search;
Localizer g_localizer;
Observation g_obs;
RecognitionResult g_rec;
StaticVector<FineSeed, 2 * kMaxFineSeeds> g_places;
LocalizerConfig g_cfg;

struct Segment {
  double ax, ay, bx, by;
};

// A 6 m x 4 m room (world frame, x in [0, 6000], y in [0, 4000]) with a sofa 1800 x 650 mm at
// x [2100, 3900], y [1700, 2350], and a pillar in the south-west corner (so the room does not look the
// same turned around).
std::vector<Segment> room() {
  std::vector<Segment> s = {{0, 0, 6000, 0}, {6000, 0, 6000, 4000}, {6000, 4000, 0, 4000}, {0, 4000, 0, 0}};
  const double box[][4] = {{2100, 1700, 3900, 2350}, {400, 400, 700, 700}};
  for (const auto& b : box) {
    s.push_back({b[0], b[1], b[2], b[1]});
    s.push_back({b[2], b[1], b[2], b[3]});
    s.push_back({b[2], b[3], b[0], b[3]});
    s.push_back({b[0], b[3], b[0], b[1]});
  }
  return s;
}

// 720 beams from `robot` (world frame), points in the robot frame.
std::vector<Point2> scan_from(const Pose2& robot) {
  const std::vector<Segment> segs = room();
  std::vector<Point2> out;
  for (int k = 0; k < 720; ++k) {
    const double a = robot.theta_rad + k * kPi / 360.0;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = 1e18;
    for (const Segment& s : segs) {
      const double ex = s.bx - s.ax, ey = s.by - s.ay;
      const double den = dx * ey - dy * ex;
      if (std::fabs(den) < 1e-12) continue;
      const double t = ((s.ax - robot.x_mm) * ey - (s.ay - robot.y_mm) * ex) / den;
      const double u = ((s.ax - robot.x_mm) * dy - (s.ay - robot.y_mm) * dx) / den;
      if (t > 1.0 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    if (best > 8000.0) continue;
    const double r = best, b = k * kPi / 360.0;
    out.push_back(Point2{static_cast<float>(r * std::cos(b)), static_cast<float>(r * std::sin(b))});
  }
  return out;
}

// Node "south" at (3000, 900), south of the sofa; optionally node "north" at (3400, 3300), turned by 150 deg,
// joined by an arc from south to north or (north_first) from north to south.
void build(bool with_north, bool north_first = false) {
  g_map.clear();
  const Pose2 south{3000.0, 900.0, 0.0}, north{3400.0, 3300.0, deg_to_rad(150.0)};
  const std::vector<Point2> s = scan_from(south);
  CHECK(g_map.add_node("south", Span<const Point2>(s.data(), s.size())) == Status::kOk);
  if (with_north) {
    const std::vector<Point2> n = scan_from(north);
    CHECK(g_map.add_node("north", Span<const Point2>(n.data(), n.size())) == Status::kOk);
    if (north_first) {
      CHECK(g_map.add_edge(1, 0, compose(inverse(north), south)) == Status::kOk);
    } else {
      CHECK(g_map.add_edge(0, 1, compose(inverse(south), north)) == Status::kOk);
    }
  }
  CHECK(g_map.finalize() == Status::kOk);
}

// A world position in the south node's frame.
Pose2 in_south(double x_mm, double y_mm, double theta_deg) {
  return compose(inverse(Pose2{3000.0, 900.0, 0.0}), Pose2{x_mm, y_mm, deg_to_rad(theta_deg)});
}

}  // namespace

TEST_GROUP(LocalSearch){};

TEST(LocalSearch, BehindTheSofaIsWhatTheLayoutNeverSaw) {
  build(false);
  CHECK_TRUE(map_has_seen(g_map, 0, in_south(3000, 1300, 0)));   // between the node point and the sofa
  CHECK_TRUE(map_has_seen(g_map, 0, in_south(600, 2600, 0)));    // past its west end, in the open
  CHECK_FALSE(map_has_seen(g_map, 0, in_south(3000, 3000, 0)));  // behind it, 650 mm past its face
  CHECK_FALSE(
      map_has_seen(g_map, 0, in_south(3000, 1600, 0)));  // 100 mm before its face: no room for the robot
}

TEST(LocalSearch, ANeighbourThatSawBehindTheSofaCounts) {
  for (const bool north_first : {false, true}) {  // the arc either way round
    build(true, north_first);
    CHECK_TRUE(map_has_seen(g_map, 0, in_south(3000, 3000, 0)));
    CHECK_FALSE(map_has_seen(g_map, 0, in_south(3000, 2000, 0)));  // inside the sofa: nobody saw it free
  }
}

TEST(LocalSearch, FindsTheTruePoseFromAStartOneSofaDepthAway) {
  build(false);
  const Pose2 truth_world{1500.0, 1200.0, deg_to_rad(30.0)};
  const std::vector<Point2> scan = scan_from(truth_world);
  const Pose2 truth = in_south(truth_world.x_mm, truth_world.y_mm, 30.0);
  const Pose2 start{truth.x_mm + 650.0, truth.y_mm - 200.0, truth.theta_rad + deg_to_rad(6.0)};
  Pose2 best;
  std::uint32_t overlap = 0;
  test::HeapGuard guard;
  const Status s = g_search.search(g_map, 0, Span<const Point2>(scan.data(), scan.size()), start, g_scorer,
                                   &best, &overlap);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
  // The grid's step is 100 mm and 3 deg: within a step of the truth.
  CHECK_TEXT(std::hypot(best.x_mm - truth.x_mm, best.y_mm - truth.y_mm) <= 110.0,
             (std::to_string(best.x_mm - truth.x_mm) + " " + std::to_string(best.y_mm - truth.y_mm)).c_str());
  CHECK(std::fabs(wrap_angle_rad(best.theta_rad - truth.theta_rad)) <= deg_to_rad(3.1));
}

TEST(LocalSearch, BadInputsAreErrors) {
  build(false);
  Pose2 best;
  std::uint32_t overlap = 0;
  CHECK(g_search.search(g_map, 0, Span<const Point2>(), Pose2{}, g_scorer, &best, &overlap) ==
        Status::kEmptyInput);
  const Point2 p{1000.0f, 0.0f};
  CHECK(g_search.search(g_map, 5, Span<const Point2>(&p, 1), Pose2{}, g_scorer, &best, &overlap) ==
        Status::kOutOfRange);
  CHECK(g_search.search(g_map, 0, Span<const Point2>(&p, 1), Pose2{}, g_scorer, nullptr, &overlap) ==
        Status::kInvalidArgument);
}

// The post-filter steps that use this room, called on their own (post_filter.h).
namespace {
StepContext room_context(const std::vector<Point2>& scan) {
  g_obs.features.clear();
  CHECK(g_obs.scan_mm.assign(Span<const Point2>(scan.data(), scan.size())) == Status::kOk);
  return StepContext{
      g_map,    g_obs,    g_cfg,       g_rec,   Span<const FineSeed>(), Span<ParticleSnapshot>(),
      g_scorer, g_search, g_localizer, g_places};
}
}  // namespace

TEST(LocalSearch, TheLocalSearchStepMovesAWeakAnswerOneSofaDepthAwayToTheTruePose) {
  build(false);
  const Pose2 truth_world{1500.0, 1200.0, deg_to_rad(30.0)};
  const std::vector<Point2> scan = scan_from(truth_world);
  const Pose2 truth = in_south(truth_world.x_mm, truth_world.y_mm, 30.0);
  StepContext ctx = room_context(scan);
  LocalizationResult answer;
  answer.converged = true;
  answer.pose = Pose2{truth.x_mm + 650.0, truth.y_mm - 200.0, truth.theta_rad + deg_to_rad(6.0)};
  answer.inlier_fraction = 0.3f;  // a weak answer
  answer.iterations = 10;
  CHECK_TRUE(search_locally(ctx, &answer));
  DOUBLES_EQUAL(truth.x_mm, answer.pose.x_mm, 20.0);
  DOUBLES_EQUAL(truth.y_mm, answer.pose.y_mm, 20.0);
  DOUBLES_EQUAL(0.0, rad_to_deg(wrap_angle_rad(answer.pose.theta_rad - truth.theta_rad)), 0.5);
  DOUBLES_EQUAL(0.769, answer.inlier_fraction, 0.02);  // measured: 0.769 (the sofa hides part of the room)
  CHECK(answer.iterations > 10);                       // the look's own iterations count
  // An answer that explains enough of the scan is not looked around.
  LocalizationResult good;
  good.converged = true;
  good.pose = truth;
  good.inlier_fraction = kLocalSearchBelowInliers;
  CHECK_FALSE(search_locally(ctx, &good));
  DOUBLES_EQUAL(truth.x_mm, good.pose.x_mm, 0.0);
}

TEST(LocalSearch, TheUnseenVetoFiresBehindTheSofaOnly) {
  build(false);
  StepContext ctx = room_context(scan_from(Pose2{3000.0, 1300.0, 0.0}));
  LocalizationResult answer;
  VetoFinding f;
  answer.pose = in_south(3000, 3000, 0);  // behind the sofa
  CHECK_TRUE(veto_unseen(ctx, answer, &f));
  answer.pose = in_south(3000, 1300, 0);  // between the node point and the sofa
  CHECK_FALSE(veto_unseen(ctx, answer, &f));
}
