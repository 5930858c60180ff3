// Tracking after the answer (issue 21, item 2): once the robot is localized, each new scan and the
// odometry since the last one keep the pose. The odometry step predicts the pose; a robust
// Gauss-Newton point-to-line match of the scan against the map's layouts corrects it. The layouts
// matched are the current node's and those of the nearest nodes (their frames related to the
// current one through the map's arcs), so that the robot is tracked across node regions: when the
// pose leaves the current node's region, it is handed to the node whose region holds it
// (Map::node_holding). Each update answers the pose, its covariance (from the match's normal
// equations) and the fit: the fraction of the scan the layouts explain. When the fit stays below
// kTrackLostFit, or the match would jump farther than kTrackJumpMm from the prediction, for
// kTrackLostScans scans in a row (the robot was carried away, the view is blocked) the tracker says
// kLost: a global localization must start it again.
// All state is inline (a few KB): keep it in static storage. No heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/answer_covariance.h"
#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

inline constexpr std::size_t kTrackMaxPoints = 360;   // scan points matched per update (evenly strided)
inline constexpr std::size_t kTrackMaxLayouts = 4;    // the current node and the nearest others
inline constexpr std::size_t kTrackIterations = 25;   // Gauss-Newton steps per update
inline constexpr float kTrackStartInlierMm = 400.0f;  // first iteration's inlier radius (shrinks)
inline constexpr float kTrackMinInlierMm = 60.0f;     // the radius it shrinks to
inline constexpr float kTrackInlierDecay = 0.7f;
inline constexpr float kTrackFitMm = 100.0f;  // fit: a scan point within this of a layout is explained
// A fit below this is a collapse. Measured (experiment 5, docs/tracking.md): tracked scans at least
// 0.61-0.72 a world, a kidnapped robot's first three scans at most about 0.5.
inline constexpr float kTrackLostFit = 0.55f;
inline constexpr std::uint8_t kTrackLostScans = 3;  // collapsed scans in a row: lost
// A match that would move the pose farther than this from the odometry's prediction is a collapse too:
// the odometry errs by a few centimetres a step, so the layouts fit somewhere else (a look-alike place:
// the robot was carried into a twin room, or the view is blocked by something that looks like a wall).
inline constexpr float kTrackJumpMm = 250.0f;
inline constexpr double kTrackMaxStepMm = 150.0;  // one Gauss-Newton step at most
inline constexpr double kTrackMaxStepRad = 0.06;
inline constexpr double kTrackMaxMotionMm = 5000.0;  // an odometry step beyond this is refused
// The match pairs a scan point with a layout line point only when both see the same face of it (the
// node point's ray and the robot's ray on the same side of the line), unless either ray grazes the
// line (|cos| to its normal below this).
inline constexpr float kTrackFaceGrazing = 0.1f;
static_assert(kTrackLostScans >= 1, "lost needs at least one collapsed scan");
static_assert(kTrackInlierDecay > 0.0f && kTrackInlierDecay < 1.0f, "the inlier radius must shrink");

enum class TrackStatus : std::uint8_t { kIdle, kTracking, kLost };
const char* track_status_name(TrackStatus s);  // "idle", "tracking", "lost"

struct TrackConfig {
  float fit_mm = kTrackFitMm;
  float lost_fit = kTrackLostFit;
  std::uint8_t lost_scans = kTrackLostScans;
  float jump_mm = kTrackJumpMm;
  bool same_face = true;  // the match's face rule (kTrackFaceGrazing); off only to measure what it does
};

struct TrackResult {
  TrackStatus status = TrackStatus::kIdle;
  std::uint16_t node = 0;  // the node whose frame `pose` is in
  Pose2 pose;              // {R} in {N}, after the match (the last good pose when lost)
  Pose2 predicted;         // the odometry's prediction, in the same node's frame
  // Row-major over (x_mm, y_mm, theta_rad) in the node's frame: the match's normal equations scaled
  // by the residuals' variance. Not valid when too few points matched.
  AnswerCovariance covariance;
  float fit = 0.0f;                  // fraction of the scan within fit_mm of a layout at `pose`
  float correction_mm = 0.0f;        // how far the match moved the pose from the prediction
  bool jumped = false;               // correction_mm beyond jump_mm: the match was not taken
  std::uint8_t collapsed_scans = 0;  // updates in a row whose fit was below lost_fit
  std::uint16_t points_used = 0;     // scan points matched
  std::uint8_t layouts = 0;          // layouts matched against
  bool node_changed = false;         // handed to another node's region at this update
  std::uint32_t updates = 0;         // since start()
};

class Tracker {
 public:
  // Starts tracking at `pose` in `node`'s frame (a localized answer). kMapNotFinalized,
  // kOutOfRange for a node not in the map, kNonFiniteInput for a NaN pose.
  Status start(const Map& map, std::uint16_t node, const Pose2& pose, const TrackConfig& config = {});
  // One update: `motion` is the odometry step since the last update (the robot frame at the last
  // pose), `scan_mm` the new scan ({R}, mm). kInvalidArgument when not tracking (idle or lost),
  // kNonFiniteInput for a NaN motion, kOutOfRange for a step beyond kTrackMaxMotionMm, kEmptyInput
  // for an empty scan (the state is unchanged on any error).
  Status update(const Map& map, const Pose2& motion, Span<const Point2> scan_mm, TrackResult* out);
  void reset();
  TrackStatus status() const { return status_; }
  std::uint16_t node() const { return node_; }
  const Pose2& pose() const { return pose_; }

 private:
  struct Layout {
    std::uint16_t node = 0;
    Pose2 in_current;  // that node's frame in the current node's frame
    NodeGridView view;
  };
  void choose_layouts(const Map& map);
  void subsample(Span<const Point2> scan_mm);
  // Squared distance of q (current frame) to the nearest layout; its point and normal in the current
  // frame. False when no layout has a point within reach.
  // same_face: a line point explains q only when the robot at (rx, ry) sees the face the node point saw.
  bool nearest(float qx, float qy, float rx, float ry, bool same_face, float* d2, float* mx, float* my,
               float* nx, float* ny, bool* line) const;
  Pose2 match(const Pose2& start, TrackResult* out) const;
  float fit_at(const Pose2& pose) const;
  void hand_over(const Map& map, TrackResult* out);

  TrackStatus status_ = TrackStatus::kIdle;
  TrackConfig config_;
  std::uint16_t node_ = 0;
  Pose2 pose_;
  std::uint8_t collapsed_ = 0;
  std::uint32_t updates_ = 0;
  Layout layouts_[kTrackMaxLayouts];
  std::uint8_t layout_count_ = 0;
  Point2 points_[kTrackMaxPoints];
  std::uint32_t point_count_ = 0;
};

// Static footprint of a Tracker.
inline constexpr std::size_t kTrackerStaticBytes = sizeof(Tracker);

}  // namespace hybridloc::algo
