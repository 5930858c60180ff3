// LocalizationService's `track` command (docs/firmware.md, "track"): after a `localized` answer, each
// request moves the pose by the odometry since the last one (the board's odometry, the `odom` feed,
// or dx_mm / dy_mm / dtheta_deg given in the request) and matches a fresh merged scan against the
// map's layouts (algo::Tracker). The answer: pose, covariance, fit, node, status tracking / lost.
#include <cmath>
#include <cstdio>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/tracker.h"
#include "hybridloc/firmware/service.h"

namespace hybridloc::firmware {

void LocalizationService::start_tracking(algo::PlaceAnswer answer) {
  tracker_.reset();
  track_has_odometry_ = false;
  if (answer != algo::PlaceAnswer::kLocalized) return;
  if (tracker_.start(map_, result_.node, result_.pose) != Status::kOk) return;
  track_has_odometry_ = odometry_at(board_->now_us(), &track_odometry_);
}

// The motion since the last answer, in the robot frame there: the request's, else the odometry's.
// *source: where it came from; false with *problem when there is none.
bool LocalizationService::track_motion(algo::Pose2* motion, const char** source, const char** problem) {
  double dx = 0.0, dy = 0.0, dtheta_deg = 0.0;
  const Status sx = request_.number("dx_mm", &dx);
  const Status sy = request_.number("dy_mm", &dy);
  const Status st = request_.number("dtheta_deg", &dtheta_deg);
  if (sx != Status::kEmptyInput || sy != Status::kEmptyInput || st != Status::kEmptyInput) {
    if (sx != Status::kOk || sy != Status::kOk || st != Status::kOk) {
      *problem = "the motion needs all three numbers dx_mm, dy_mm and dtheta_deg";
      return false;
    }
    *motion = algo::Pose2{dx, dy, algo::wrap_angle_rad(algo::deg_to_rad(dtheta_deg))};
    *source = "request";
    return true;
  }
  hal::OdometryPose now;
  if (!odometry_at(board_->now_us(), &now)) {
    *problem =
        "no odometry: the board has none and no `odom` pose answers now; give dx_mm, dy_mm, dtheta_deg";
    return false;
  }
  if (!track_has_odometry_) {
    // No odometry pose at the localized answer: the first pose seen is the reference (no motion).
    track_odometry_ = now;
    track_has_odometry_ = true;
  }
  const algo::Pose2 a{track_odometry_.x_mm, track_odometry_.y_mm, track_odometry_.theta_rad};
  const algo::Pose2 b{now.x_mm, now.y_mm, now.theta_rad};
  *motion = algo::compose(algo::inverse(a), b);
  *source = odometry_source();
  return true;
}

void LocalizationService::track(JsonWriter& out) {
  const std::uint64_t start_us = board_->now_us();
  if (!map_loaded_) {
    error(out, "bad track", map_reason_);
    return;
  }
  if (tracker_.status() == algo::TrackStatus::kIdle) {
    error(out, "bad track", "not tracking: track follows a `localized` answer (send localize)");
    return;
  }
  if (tracker_.status() == algo::TrackStatus::kLost) {
    write_lost(out, "still lost: send localize to start a global localization", start_us);
    return;
  }
  algo::Pose2 motion;
  const char* source = "";
  const char* problem = "";
  if (!track_motion(&motion, &source, &problem)) {
    error(out, "bad track", problem);
    return;
  }
  degraded_.clear();
  observation_.scan_mm.clear();
  collect_scan();
  if (observation_.scan_mm.empty()) {
    error(out, "track failed", "no laser scan: the lasers are down");
    return;
  }
  const Status s = tracker_.update(map_, motion, observation_.scan_mm.span(), &track_result_);
  if (s != Status::kOk) {
    error(out, "track failed", status_message(s));
    return;
  }
  ++counters_.track_updates;
  // The next motion is since this answer, whichever source gave this one.
  hal::OdometryPose now;
  if (odometry_at(board_->now_us(), &now)) {
    track_odometry_ = now;
    track_has_odometry_ = true;
  }
  if (track_result_.status == algo::TrackStatus::kLost) {
    ++counters_.track_lost;
    write_lost(
        out,
        "lost: the layouts explain too little of the scan, or fit it only far from the odometry's pose "
        "(the robot was moved, or the view is blocked); send localize to start a global localization",
        start_us);
    return;
  }
  write_track(out, motion, source, start_us);
}

void LocalizationService::write_track(JsonWriter& out, const algo::Pose2& motion, const char* source,
                                      std::uint64_t start_us) {
  const algo::TrackResult& r = track_result_;
  const algo::MapNode& node = map_.node(r.node);
  const algo::Pose2 m = algo::compose(node.pose_in_map, r.pose);
  out.begin_object();
  out.field("status", algo::track_status_name(r.status));
  const char* reason = "";
  if (r.collapsed_scans > 0) {
    reason = r.jumped
                 ? "the layouts fit this scan only far from where the odometry puts the robot (a look-alike "
                   "place?): the pose follows the odometry"
                 : "the layouts explain little of this scan: the pose follows the odometry";
  }
  out.field("reason", reason);
  out.field("node", node.name.text);
  out.field("x_mm", r.pose.x_mm, 1);
  out.field("y_mm", r.pose.y_mm, 1);
  out.field("theta_deg", algo::rad_to_deg(r.pose.theta_rad), 2);
  out.field("map_x_mm", m.x_mm, 1);
  out.field("map_y_mm", m.y_mm, 1);
  out.field("map_theta_deg", algo::rad_to_deg(m.theta_rad), 2);
  out.begin_array("covariance");
  for (int i = 0; i < 9; ++i) {
    if (r.covariance.valid) {
      out.number(r.covariance.values[i], i % 4 == 0 && i != 8 ? 2 : 8);
    } else {
      out.null();
    }
  }
  out.end_array();
  out.field("fit", r.fit, 3);
  out.field("correction_mm", r.correction_mm, 1);
  out.field_bool("jumped", r.jumped);
  out.field_int("collapsed_scans", r.collapsed_scans);
  out.field_bool("node_changed", r.node_changed);
  out.field_int("layouts", r.layouts);
  out.field_int("points_used", r.points_used);
  out.key("motion");
  out.begin_object();
  out.field("dx_mm", motion.x_mm, 1);
  out.field("dy_mm", motion.y_mm, 1);
  out.field("dtheta_deg", algo::rad_to_deg(motion.theta_rad), 2);
  out.field("source", source);
  out.end_object();
  out.begin_array("degraded");
  for (const char* d : degraded_) out.string(d);
  out.end_array();
  out.field_int("scan_points", static_cast<std::int64_t>(observation_.scan_mm.size()));
  out.field_int("updates", r.updates);
  out.field("ms", static_cast<double>(board_->now_us() - start_us) / 1000.0, 1);
  out.end_object();
}

void LocalizationService::write_lost(JsonWriter& out, const char* reason, std::uint64_t start_us) {
  out.begin_object();
  out.field("status", "lost");
  out.field("reason", reason);
  out.field("fit", track_result_.fit, 3);
  out.field_int("collapsed_scans", track_result_.collapsed_scans);
  out.field_int("updates", track_result_.updates);
  out.field("ms", static_cast<double>(board_->now_us() - start_us) / 1000.0, 1);
  out.end_object();
}

}  // namespace hybridloc::firmware
