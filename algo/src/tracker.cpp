// Tracking after the answer (tracker.h): odometry prediction, a robust point-to-line match against the
// nearest nodes' layouts, the fit, lost after kTrackLostScans collapsed scans, the hand-over between
// node regions.
#include "hybridloc/algo/tracker.h"

#include <cmath>

#include "hybridloc/algo/eigen.h"

namespace hybridloc::algo {

const char* track_status_name(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTracking:
      return "tracking";
    case TrackStatus::kLost:
      return "lost";
    case TrackStatus::kIdle:
      break;
  }
  return "idle";
}

Status Tracker::start(const Map& map, std::uint16_t node, const Pose2& pose, const TrackConfig& config) {
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (node >= map.node_count()) return Status::kOutOfRange;
  if (!is_finite(pose)) return Status::kNonFiniteInput;
  reset();
  config_ = config;
  node_ = node;
  pose_ = pose;
  status_ = TrackStatus::kTracking;
  return Status::kOk;
}

void Tracker::reset() {
  status_ = TrackStatus::kIdle;
  collapsed_ = 0;
  updates_ = 0;
  layout_count_ = 0;
  point_count_ = 0;
}

void Tracker::choose_layouts(const Map& map) {
  // The current node first, then the nearest node points (through the arcs) of the others.
  layout_count_ = 0;
  layouts_[layout_count_++] = Layout{node_, Pose2{}, map.grids().view(node_)};
  double chosen_d2[kTrackMaxLayouts] = {0.0};
  for (std::size_t j = 0; j < map.node_count(); ++j) {
    if (j == node_) continue;
    Pose2 in_current;
    if (map.relative_pose(node_, static_cast<std::uint16_t>(j), &in_current) != Status::kOk) continue;
    const double dx = in_current.x_mm - pose_.x_mm, dy = in_current.y_mm - pose_.y_mm;
    const double d2 = dx * dx + dy * dy;
    std::size_t at = layout_count_;
    while (at > 1 && chosen_d2[at - 1] > d2) --at;
    if (at >= kTrackMaxLayouts) continue;
    const std::size_t last = layout_count_ < kTrackMaxLayouts ? layout_count_ : kTrackMaxLayouts - 1;
    for (std::size_t k = last; k > at; --k) {
      layouts_[k] = layouts_[k - 1];
      chosen_d2[k] = chosen_d2[k - 1];
    }
    layouts_[at] = Layout{static_cast<std::uint16_t>(j), in_current, map.grids().view(j)};
    chosen_d2[at] = d2;
    if (layout_count_ < kTrackMaxLayouts) ++layout_count_;
  }
}

void Tracker::subsample(Span<const Point2> scan_mm) {
  point_count_ = 0;
  const std::size_t n = scan_mm.size();
  const std::size_t stride = n > kTrackMaxPoints ? (n + kTrackMaxPoints - 1) / kTrackMaxPoints : 1;
  for (std::size_t i = 0; i < n && point_count_ < kTrackMaxPoints; i += stride) {
    if (is_finite(scan_mm[i])) points_[point_count_++] = scan_mm[i];
  }
}

bool Tracker::nearest(float qx, float qy, float rx, float ry, bool same_face, float* d2, float* mx, float* my,
                      float* nx, float* ny, bool* line) const {
  bool found = false;
  bool current_explains = false;
  const float prefer2 = config_.fit_mm * config_.fit_mm;
  for (std::uint8_t k = 0; k < layout_count_; ++k) {
    const Layout& l = layouts_[k];
    const float c = static_cast<float>(std::cos(l.in_current.theta_rad)),
                s = static_cast<float>(std::sin(l.in_current.theta_rad));
    const float tx = static_cast<float>(l.in_current.x_mm), ty = static_cast<float>(l.in_current.y_mm);
    // q in the layout's frame: R^T (q - t).
    const float lx = c * (qx - tx) + s * (qy - ty), ly = -s * (qx - tx) + c * (qy - ty);
    const GridPoint& m = l.view.nearest_point(lx, ly);
    if (&m == l.view.points + l.view.point_count) continue;  // the far sentinel: nothing near
    // A wall's face seen from the node point (the layout's origin) explains only points seen on the
    // same face: the back of a cupboard is not its front.
    if (same_face && config_.same_face && m.slack2_mm2 > 0.0f) {
      const float rlx = c * (rx - tx) + s * (ry - ty), rly = -s * (rx - tx) + c * (ry - ty);
      const float seen = m.nx * m.x_mm + m.ny * m.y_mm;          // n · (m - node point)
      const float sees = m.nx * (lx - rlx) + m.ny * (ly - rly);  // n · (q - robot)
      const float seen_len = std::sqrt(m.x_mm * m.x_mm + m.y_mm * m.y_mm);
      const float sees_len = std::sqrt((lx - rlx) * (lx - rlx) + (ly - rly) * (ly - rly));
      if (seen * sees < 0.0f && std::fabs(seen) > kTrackFaceGrazing * seen_len &&
          std::fabs(sees) > kTrackFaceGrazing * sees_len)
        continue;
    }
    const float dx = lx - m.x_mm, dy = ly - m.y_mm;
    const float dn = m.nx * dx + m.ny * dy;
    const float r2 = dx * dx + dy * dy;
    const bool on_line = m.slack2_mm2 > 0.0f && dn * dn >= r2 - m.slack2_mm2;
    const float dist2 = on_line ? dn * dn : r2;
    // The current node's layout first: the others are in its frame through the arcs, whose error
    // would pull the pose; they explain what the current layout does not (beyond fit_mm).
    if (found && (dist2 >= *d2 || (k > 0 && current_explains))) continue;
    if (k == 0) current_explains = dist2 < prefer2;
    found = true;
    *d2 = dist2;
    *mx = c * m.x_mm - s * m.y_mm + tx;
    *my = s * m.x_mm + c * m.y_mm + ty;
    *nx = c * m.nx - s * m.ny;
    *ny = s * m.nx + c * m.ny;
    *line = on_line;
  }
  return found;
}

float Tracker::fit_at(const Pose2& pose) const {
  if (point_count_ == 0) return 0.0f;
  const float c = static_cast<float>(std::cos(pose.theta_rad)),
              s = static_cast<float>(std::sin(pose.theta_rad));
  const float r2 = config_.fit_mm * config_.fit_mm;
  std::uint32_t explained = 0;
  for (std::uint32_t i = 0; i < point_count_; ++i) {
    const float qx = c * points_[i].x_mm - s * points_[i].y_mm + static_cast<float>(pose.x_mm);
    const float qy = s * points_[i].x_mm + c * points_[i].y_mm + static_cast<float>(pose.y_mm);
    float d2 = 0.0f, mx = 0.0f, my = 0.0f, nx = 0.0f, ny = 0.0f;
    bool line = false;
    if (nearest(qx, qy, static_cast<float>(pose.x_mm), static_cast<float>(pose.y_mm), false, &d2, &mx, &my,
                &nx, &ny, &line) &&
        d2 < r2)
      ++explained;
  }
  return static_cast<float>(explained) / static_cast<float>(point_count_);
}

// Iteratively reweighted Gauss-Newton with a shrinking inlier radius (truncated least squares),
// point-to-line residuals at line points; the covariance from the last iteration's normal equations.
Pose2 Tracker::match(const Pose2& start, TrackResult* out) const {
  Pose2 pose = start;
  float inlier_mm = kTrackStartInlierMm;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sum_r2 = 0.0;
  std::uint32_t used = 0;
  for (std::size_t it = 0; it < kTrackIterations; ++it) {
    const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
    const float r2max = inlier_mm * inlier_mm;
    H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    sum_r2 = 0.0;
    used = 0;
    for (std::uint32_t i = 0; i < point_count_; ++i) {
      const double px = points_[i].x_mm, py = points_[i].y_mm;
      const double qx = c * px - s * py + pose.x_mm, qy = s * px + c * py + pose.y_mm;
      float d2 = 0.0f, mx = 0.0f, my = 0.0f, nx = 0.0f, ny = 0.0f;
      bool line = false;
      if (!nearest(static_cast<float>(qx), static_cast<float>(qy), static_cast<float>(pose.x_mm),
                   static_cast<float>(pose.y_mm), true, &d2, &mx, &my, &nx, &ny, &line))
        continue;
      if (d2 >= r2max) continue;
      ++used;
      const double ax = -s * px - c * py, ay = c * px - s * py;  // d(R p)/dθ
      const double dx = qx - mx, dy = qy - my;
      if (line) {
        const double dn = nx * dx + ny * dy;
        const Eigen::Vector3d J(nx, ny, nx * ax + ny * ay);
        H += J * J.transpose();
        g += J * dn;
        sum_r2 += dn * dn;
      } else {
        const Eigen::Vector3d Jx(1.0, 0.0, ax), Jy(0.0, 1.0, ay);
        H += Jx * Jx.transpose() + Jy * Jy.transpose();
        g += Jx * dx + Jy * dy;
        sum_r2 += dx * dx + dy * dy;
      }
    }
    if (used < 3) break;
    Eigen::Matrix3d damped = H;
    for (int k = 0; k < 3; ++k) damped(k, k) += 1e-3 * H(k, k) + 1e-6;
    Eigen::Vector3d delta = -damped.ldlt().solve(g);
    if (!delta.allFinite()) break;
    const double step_mm = std::hypot(delta(0), delta(1));
    if (step_mm > kTrackMaxStepMm) delta *= kTrackMaxStepMm / step_mm;
    if (std::fabs(delta(2)) > kTrackMaxStepRad) delta *= kTrackMaxStepRad / std::fabs(delta(2));
    pose.x_mm += delta(0);
    pose.y_mm += delta(1);
    pose.theta_rad = wrap_angle_rad(pose.theta_rad + delta(2));
    const bool at_min = inlier_mm <= kTrackMinInlierMm;
    if (at_min && std::hypot(delta(0), delta(1)) < 0.05 && std::fabs(delta(2)) < 1e-5) break;
    inlier_mm =
        inlier_mm * kTrackInlierDecay < kTrackMinInlierMm ? kTrackMinInlierMm : inlier_mm * kTrackInlierDecay;
  }
  out->points_used = static_cast<std::uint16_t>(used);
  out->covariance = AnswerCovariance();
  if (used > 3) {
    // σ² of the residuals, no smaller than the laser's few millimetres.
    double var = sum_r2 / static_cast<double>(used - 3);
    if (var < 25.0) var = 25.0;
    Eigen::Matrix3d damped = H;
    for (int k = 0; k < 3; ++k) damped(k, k) += 1e-6;
    const Eigen::Matrix3d cov = var * damped.ldlt().solve(Eigen::Matrix3d::Identity());
    if (cov.allFinite()) {
      out->covariance.valid = true;
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) out->covariance.values[r * 3 + k] = cov(r, k);
      }
    }
  }
  return pose;
}

void Tracker::hand_over(const Map& map, TrackResult* out) {
  const MapNode& own = map.node(node_);
  const Point2 here{static_cast<float>(pose_.x_mm), static_cast<float>(pose_.y_mm)};
  if (own.region_mm.size() >= 3 && polygon_contains(own.region_mm.data(), own.region_mm.size(), here)) return;
  std::uint16_t holder = node_;
  Pose2 in_holder;
  if (map.node_holding(node_, pose_, &holder, &in_holder) != Status::kOk || holder == node_) return;
  // Into the holder's frame; the prediction and the covariance with it (rotated by the arc).
  Pose2 holder_in_own;
  if (map.relative_pose(node_, holder, &holder_in_own) != Status::kOk) return;
  const Pose2 own_in_holder = inverse(holder_in_own);
  out->predicted = compose(own_in_holder, out->predicted);
  if (out->covariance.valid) {
    const double c = std::cos(own_in_holder.theta_rad), s = std::sin(own_in_holder.theta_rad);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    R(0, 0) = c;
    R(0, 1) = -s;
    R(1, 0) = s;
    R(1, 1) = c;
    Eigen::Matrix3d cov;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) cov(r, k) = out->covariance.values[r * 3 + k];
    }
    const Eigen::Matrix3d rotated = R * cov * R.transpose();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) out->covariance.values[r * 3 + k] = rotated(r, k);
    }
  }
  node_ = holder;
  pose_ = in_holder;
  out->node_changed = true;
}

Status Tracker::update(const Map& map, const Pose2& motion, Span<const Point2> scan_mm, TrackResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  if (status_ != TrackStatus::kTracking) return Status::kInvalidArgument;
  if (!map.finalized() || node_ >= map.node_count()) return Status::kMapNotFinalized;
  if (!is_finite(motion)) return Status::kNonFiniteInput;
  if (std::hypot(motion.x_mm, motion.y_mm) > kTrackMaxMotionMm) return Status::kOutOfRange;
  if (scan_mm.empty()) return Status::kEmptyInput;
  *out = TrackResult();
  const Pose2 predicted = compose(pose_, motion);
  pose_ = predicted;
  choose_layouts(map);
  subsample(scan_mm);
  const Pose2 matched = match(predicted, out);
  const float fit = fit_at(matched);
  ++updates_;
  out->correction_mm =
      static_cast<float>(std::hypot(matched.x_mm - predicted.x_mm, matched.y_mm - predicted.y_mm));
  out->jumped = out->correction_mm > config_.jump_mm;
  if (fit < config_.lost_fit || out->jumped) {
    // A collapse: the match is not trusted (it explains too little, or it would move the pose farther
    // than the odometry errs: a look-alike place elsewhere), the pose goes on by the odometry alone.
    ++collapsed_;
    const float predicted_fit = fit_at(predicted);
    out->fit = predicted_fit > fit ? predicted_fit : fit;
    out->covariance = AnswerCovariance();
  } else {
    collapsed_ = 0;
    pose_ = matched;
    out->fit = fit;
  }
  out->predicted = predicted;
  out->layouts = layout_count_;
  hand_over(map, out);
  if (collapsed_ >= config_.lost_scans) status_ = TrackStatus::kLost;
  out->status = status_;
  out->node = node_;
  out->pose = pose_;
  out->collapsed_scans = collapsed_;
  out->updates = updates_;
  return Status::kOk;
}

}  // namespace hybridloc::algo
