// The suggested motion of the second look (look_again.h): for each of the two places, the map as it
// would be around the robot (every node's layout connected to the place's node, in its frame); rays
// cast in it from where the place puts the robot after a motion; the motion whose expected scans
// differ most, among those whose straight path is free in the scan now and in both places' maps.
#include <cmath>

#include "hybridloc/algo/grid_image.h"
#include "hybridloc/algo/look_again.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

// The map around one place: each connected node's grid image, and the place's node frame in it.
struct PlaceMap {
  NodeGridView views[kMaxNodes];
  Pose2 place_in_view[kMaxNodes];  // the place's node frame in that node's frame
  std::size_t count = 0;
  Pose2 pose;  // the robot at the place, in the place's node frame
};

void place_map(const Map& map, std::uint16_t node, const Pose2& pose, PlaceMap* out) {
  out->count = 0;
  out->pose = pose;
  for (std::uint16_t k = 0; k < map.node_count() && k < map.grids().node_count(); ++k) {
    Pose2 place_in_k;
    if (k == node) {
      place_in_k = Pose2{};
    } else if (map.relative_pose(k, node, &place_in_k) != Status::kOk) {
      continue;
    }
    out->views[out->count] = map.grids().view(k);
    out->place_in_view[out->count] = place_in_k;
    ++out->count;
  }
}

bool inside(const NodeGridView& v, const Point2& q) {
  const float gx = (q.x_mm - v.origin_x_mm) / kGridCellMm, gy = (q.y_mm - v.origin_y_mm) / kGridCellMm;
  return gx >= 0.0f && gy >= 0.0f && gx < static_cast<float>(v.width) && gy < static_cast<float>(v.height);
}

enum class Cell : std::uint8_t { kUnknown, kFree, kOccupied };

// A point of the place's node frame in the map around it: occupied in some layout that holds it, free
// when some layout holds it and none has it occupied, unknown when no layout holds it.
Cell cell_at(const PlaceMap& m, const Point2& p) {
  Cell c = Cell::kUnknown;
  for (std::size_t k = 0; k < m.count; ++k) {
    const Point2 q = transform(m.place_in_view[k], p);
    if (!inside(m.views[k], q)) continue;
    if (m.views[k].occupied_at(q.x_mm, q.y_mm)) return Cell::kOccupied;
    c = Cell::kFree;
  }
  return c;
}

// The straight path by `motion` (robot frame) in the map around the place: three lines, the path and
// its two sides kLookClearanceMm off, cross no occupied and no unknown cell up to kLookClearanceMm
// beyond the end. (Lines, not a distance to the nearest layout point: a stray point of a layout, where
// the mapper's scans saw something once, blocks one line, not every direction around it.)
bool path_free(const PlaceMap& m, const Pose2& motion) {
  const double d = std::hypot(motion.x_mm, motion.y_mm);
  if (!(d > 0.0)) return false;
  const double ux = motion.x_mm / d, uy = motion.y_mm / d;
  const double offsets[3] = {-kLookClearanceMm, 0.0, kLookClearanceMm};
  for (double off : offsets) {
    // From the robot's own radius on: within it, a layout's cell is where the robot stands.
    for (double t = kLookClearanceMm; t <= d + kLookClearanceMm; t += kLookPathStepMm) {
      const Point2 q = transform(
          m.pose, Point2{static_cast<float>(t * ux - off * uy), static_cast<float>(t * uy + off * ux)});
      if (cell_at(m, q) != Cell::kFree) return false;
    }
  }
  return true;
}

// The same path in the robot's scan now (robot frame): no point ahead within kLookClearanceMm of it
// (points within kLookClearanceMm of the robot are the robot itself).
bool path_free_in_scan(Span<const Point2> scan_mm, const Pose2& motion) {
  const double d = std::hypot(motion.x_mm, motion.y_mm);
  if (!(d > 0.0)) return false;
  const double ux = motion.x_mm / d, uy = motion.y_mm / d;
  const double self2 = static_cast<double>(kLookClearanceMm) * kLookClearanceMm;
  for (const Point2& p : scan_mm) {
    // Within the robot's own radius: the robot itself (a laser sees the other unit's housing).
    if (static_cast<double>(p.x_mm) * p.x_mm + static_cast<double>(p.y_mm) * p.y_mm < self2) continue;
    const double along = p.x_mm * ux + p.y_mm * uy;
    if (along <= 0.0) continue;  // behind the robot: not on the way
    const double t = along > d ? d : along;
    if (std::hypot(p.x_mm - t * ux, p.y_mm - t * uy) < kLookClearanceMm) return false;
  }
  return true;
}

// Expected ranges of kLookRays rays from `at` (the place's node frame), robot-frame ray k at k * 5°:
// the first occupied cell; kLookRayMaxMm when the ray leaves what the map knows or hits nothing.
void expected_scan(const PlaceMap& m, const Pose2& at, float* range_mm) {
  for (std::size_t k = 0; k < kLookRays; ++k) {
    const double a = at.theta_rad + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(kLookRays);
    const float c = static_cast<float>(std::cos(a)), s = static_cast<float>(std::sin(a));
    float r = kLookRayMaxMm;
    for (float t = kGridCellMm; t < kLookRayMaxMm; t += kGridCellMm) {
      const Cell cell =
          cell_at(m, Point2{static_cast<float>(at.x_mm) + c * t, static_cast<float>(at.y_mm) + s * t});
      if (cell == Cell::kUnknown) break;
      if (cell == Cell::kOccupied) {
        r = t;
        break;
      }
    }
    range_mm[k] = r;
  }
}

// Rays whose expected ranges differ by more than kLookRangeDiffMm (a ray without a range in either
// place has no expectation and does not count).
std::uint16_t differing(const PlaceMap& a, const Pose2& pa, const PlaceMap& b, const Pose2& pb) {
  float ra[kLookRays], rb[kLookRays];
  expected_scan(a, pa, ra);
  expected_scan(b, pb, rb);
  std::uint16_t n = 0;
  for (std::size_t k = 0; k < kLookRays; ++k) {
    if (!(ra[k] < kLookRayMaxMm) || !(rb[k] < kLookRayMaxMm)) continue;
    n += std::fabs(ra[k] - rb[k]) > kLookRangeDiffMm ? 1u : 0u;
  }
  return n;
}

}  // namespace

bool LookAgain::other_place(const Map& map, const LocalizationResult& result, std::uint16_t* node,
                            Pose2* pose) const {
  if (result.has_other_place) {
    *node = result.other_place;
    *pose = result.other_pose;
    return true;
  }
  // The heaviest earlier sample elsewhere (samples that did not converge), else a kept place elsewhere.
  const Particle* best = nullptr;
  for (std::uint16_t i = 0; i < sample_count_; ++i) {
    const Particle& p = samples_[i];
    if (best != nullptr && p.weight <= best->weight) continue;
    if (same_place(map, result.node, result.pose, p.node, Pose2{p.x_mm, p.y_mm, p.theta_rad})) continue;
    best = &p;
  }
  if (best != nullptr) {
    *node = best->node;
    *pose = Pose2{best->x_mm, best->y_mm, best->theta_rad};
    return true;
  }
  for (const LookPlace& p : places_) {
    if (same_place(map, result.node, result.pose, p.node, p.pose)) continue;
    *node = p.node;
    *pose = p.pose;
    return true;
  }
  return false;
}

SuggestedMotion LookAgain::suggest(const Map& map, const LocalizationResult& result,
                                   Span<const Point2> scan_mm, double free_mm) const {
  SuggestedMotion m;
  m.node_a = result.node;
  m.pose_a = result.pose;
  if (result.node >= map.node_count()) return m;
  // No other place (every recognized object has a twin, the layout explains too little, ...): the
  // longest free motion all the same, for a new view (b is a itself: no ray can differ).
  m.has_other = other_place(map, result, &m.node_b, &m.pose_b);
  if (!m.has_other) {
    m.node_b = m.node_a;
    m.pose_b = m.pose_a;
  }
  if (!(free_mm >= kLookMinFreeMm)) free_mm = kLookMinFreeMm;
  PlaceMap a, b;  // about 1.3 KB each
  place_map(map, m.node_a, m.pose_a, &a);
  place_map(map, m.node_b, m.pose_b, &b);
  m.differing_rays_now = differing(a, m.pose_a, b, m.pose_b);
  m.verdict = MotionVerdict::kNoFreePath;
  std::uint16_t best = m.differing_rays_now;
  double longest = 0.0;
  for (std::size_t d = 0; d < kLookDistances; ++d) {
    const double dist = free_mm * kLookDistanceShares[d];
    for (std::size_t h = 0; h < kLookHeadings; ++h) {
      const double heading = wrap_angle_rad(2.0 * kPi * static_cast<double>(h) / kLookHeadings);
      const Pose2 motion{dist * std::cos(heading), dist * std::sin(heading), 0.0};
      if (!path_free_in_scan(scan_mm, motion)) {
        ++m.blocked_by_scan;
        continue;
      }
      if (!path_free(a, motion) || !path_free(b, motion)) {
        ++m.blocked_by_map;
        continue;
      }
      ++m.free_paths;
      const std::uint16_t n = differing(a, compose(m.pose_a, motion), b, compose(m.pose_b, motion));
      const bool better = n > best;  // ties: the shorter motion, tried first
      // No motion tells them apart better than here: the longest free one, for a new view.
      const bool new_view = m.verdict != MotionVerdict::kSuggested && dist > longest;
      if (!better && !new_view) continue;
      if (better) best = n;
      m.verdict = better ? MotionVerdict::kSuggested : MotionVerdict::kNewView;
      longest = dist > longest ? dist : longest;
      m.motion = motion;
      m.heading_rad = heading;
      m.distance_mm = dist;
      m.differing_rays = n;
    }
  }
  return m;
}

}  // namespace hybridloc::algo
