// The suggested motion of the second look (look_again.h): rays cast in two places' grid images, from
// where each place puts the robot after a motion; the motion whose expected scans differ most, among
// those whose straight path is free in both layouts.
#include <cmath>

#include "hybridloc/algo/grid_image.h"
#include "hybridloc/algo/look_again.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

// The straight path from `from` by `motion` (robot frame) keeps kLookClearanceMm from every layout
// point of the view and stays inside its grid.
bool path_free(const NodeGridView& v, const Pose2& from, const Pose2& motion) {
  const double d = std::hypot(motion.x_mm, motion.y_mm);
  const std::size_t steps = static_cast<std::size_t>(d / kLookPathStepMm) + 1;
  const float clearance2 = kLookClearanceMm * kLookClearanceMm;
  for (std::size_t i = 0; i <= steps; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(steps);
    const Point2 q =
        transform(from, Point2{static_cast<float>(f * motion.x_mm), static_cast<float>(f * motion.y_mm)});
    const float gx = (q.x_mm - v.origin_x_mm) / kGridCellMm, gy = (q.y_mm - v.origin_y_mm) / kGridCellMm;
    if (!(gx >= 0.0f) || !(gy >= 0.0f) || gx >= static_cast<float>(v.width) ||
        gy >= static_cast<float>(v.height))
      return false;
    const GridPoint& m = v.nearest_point(q.x_mm, q.y_mm);
    const float dx = q.x_mm - m.x_mm, dy = q.y_mm - m.y_mm;
    if (dx * dx + dy * dy < clearance2) return false;
  }
  return true;
}

// Expected ranges of kLookRays rays from `at` (in the view's node frame), robot-frame ray k at k * 5°.
void expected_scan(const NodeGridView& v, const Pose2& at, float* range_mm) {
  for (std::size_t k = 0; k < kLookRays; ++k) {
    const double a = at.theta_rad + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(kLookRays);
    const float c = static_cast<float>(std::cos(a)), s = static_cast<float>(std::sin(a));
    float r = kLookRayMaxMm;
    for (float t = kGridCellMm; t < kLookRayMaxMm; t += kGridCellMm) {
      const float x = static_cast<float>(at.x_mm) + c * t, y = static_cast<float>(at.y_mm) + s * t;
      const float gx = (x - v.origin_x_mm) / kGridCellMm, gy = (y - v.origin_y_mm) / kGridCellMm;
      if (!(gx >= 0.0f) || !(gy >= 0.0f) || gx >= static_cast<float>(v.width) ||
          gy >= static_cast<float>(v.height))
        break;  // beyond what the layout knows: as far as a ray goes
      if (v.occupied_at(x, y)) {
        r = t;
        break;
      }
    }
    range_mm[k] = r;
  }
}

std::uint16_t differing(const NodeGridView& va, const Pose2& a, const NodeGridView& vb, const Pose2& b) {
  float ra[kLookRays], rb[kLookRays];
  expected_scan(va, a, ra);
  expected_scan(vb, b, rb);
  std::uint16_t n = 0;
  for (std::size_t k = 0; k < kLookRays; ++k) n += std::fabs(ra[k] - rb[k]) > kLookRangeDiffMm ? 1u : 0u;
  return n;
}

}  // namespace

SuggestedMotion LookAgain::suggest(const Map& map, const LocalizationResult& result, double free_mm) const {
  SuggestedMotion m;
  m.node_a = result.node;
  m.pose_a = result.pose;
  bool has_b = false;
  if (result.has_other_place) {
    m.node_b = result.other_place;
    m.pose_b = result.other_pose;
    has_b = true;
  }
  for (const LookPlace& p : places_) {  // else the first kept place elsewhere
    if (has_b || same_place(map, result.node, result.pose, p.node, p.pose)) continue;
    m.node_b = p.node;
    m.pose_b = p.pose;
    has_b = true;
  }
  if (!has_b || result.node >= map.grids().node_count() || m.node_b >= map.grids().node_count()) return m;
  if (!(free_mm >= kLookMinFreeMm)) free_mm = kLookMinFreeMm;
  const NodeGridView va = map.grids().view(m.node_a), vb = map.grids().view(m.node_b);
  m.differing_rays_now = differing(va, m.pose_a, vb, m.pose_b);
  m.verdict = MotionVerdict::kNoFreePath;
  std::uint16_t best = 0;
  for (std::size_t d = 1; d <= kLookDistances; ++d) {
    const double dist = free_mm * static_cast<double>(d) / static_cast<double>(kLookDistances);
    for (std::size_t h = 0; h < kLookHeadings; ++h) {
      const double heading = wrap_angle_rad(2.0 * kPi * static_cast<double>(h) / kLookHeadings);
      const Pose2 motion{dist * std::cos(heading), dist * std::sin(heading), 0.0};
      if (!path_free(va, m.pose_a, motion) || !path_free(vb, m.pose_b, motion)) continue;
      ++m.free_paths;
      const std::uint16_t n = differing(va, compose(m.pose_a, motion), vb, compose(m.pose_b, motion));
      if (m.verdict == MotionVerdict::kNoFreePath) m.verdict = MotionVerdict::kNoDifference;
      if (n <= best) continue;  // ties: the shorter motion, tried first
      best = n;
      m.verdict = MotionVerdict::kSuggested;
      m.motion = motion;
      m.heading_rad = heading;
      m.distance_mm = dist;
      m.differing_rays = n;
    }
  }
  return m;
}

}  // namespace hybridloc::algo
