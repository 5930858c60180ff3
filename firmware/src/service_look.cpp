// LocalizationService, the second look (docs/firmware.md, "localize with continue"): after an
// ambiguous answer the state is kept (algo::LookAgain) with the odometry pose of the answer; a
// `localize` with "continue":true takes the motion since then (the request's motion_* fields, else the
// odometry feed: the board's, or the poses of the `odom` command), sweeps and scans again, and answers
// from the earlier samples moved by it and the new view. Every answer names a suggested motion while a
// state is kept.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/firmware/service.h"

namespace hybridloc::firmware {

bool LocalizationService::continues() const {
  const JsonField* f = request_.find("continue");
  return f != nullptr && f->kind == JsonValueKind::kBool && f->boolean;
}

void LocalizationService::drop_look(const char* why) {
  look_.drop();
  has_suggestion_ = false;
  look_state_ = why;
}

bool LocalizationService::look_motion(algo::Pose2* motion, const char** source, const char** why) {
  double x = 0.0, y = 0.0, theta_deg = 0.0;
  const Status sx = request_.number("dx_mm", &x);
  const Status sy = request_.number("dy_mm", &y);
  const Status st = request_.number("dtheta_deg", &theta_deg);
  if (sx != Status::kEmptyInput || sy != Status::kEmptyInput || st != Status::kEmptyInput) {
    if (sx != Status::kOk || sy != Status::kOk || st != Status::kOk) {
      *why = "needs all three numbers dx_mm, dy_mm and dtheta_deg (or none: the odometry)";
      return false;
    }
    if (!(std::fabs(x) <= algo::kLookMaxMotionMm && std::fabs(y) <= algo::kLookMaxMotionMm &&
          std::fabs(theta_deg) <= 3600.0)) {
      *why = "the motion is out of range";
      return false;
    }
    *motion = algo::Pose2{x, y, algo::wrap_angle_rad(algo::deg_to_rad(theta_deg))};
    *source = "request";
    return true;
  }
  hal::OdometryPose now;
  if (!look_has_odometry_ || !odometry_at(board_->now_us(), &now)) {
    *why = "no odometry since the last answer: give dx_mm, dy_mm and dtheta_deg";
    return false;
  }
  const algo::Pose2 before{look_odometry_.x_mm, look_odometry_.y_mm, look_odometry_.theta_rad};
  *motion = algo::compose(algo::inverse(before), algo::Pose2{now.x_mm, now.y_mm, now.theta_rad});
  *source = odometry_source();
  return true;
}

void LocalizationService::localize_continue(JsonWriter& out) {
  if (!map_loaded_) {
    error(out, "cannot continue", map_reason_);
    return;
  }
  if (!look_.active()) {
    error(out, "cannot continue", look_state_);
    return;
  }
  algo::Pose2 motion;
  const char* why = "";
  if (!look_motion(&motion, &look_motion_source_, &why)) {
    error(out, "cannot continue", why);  // the state stays: the next request may give the motion
    return;
  }
  sweep_.may_stop = false;  // the whole sweep: the look weighs every view (begin_sweep ran in localize)
  const std::uint64_t start_us = begin_localization();
  collect();
  Outcome o;
  if (observation_.scan_mm.empty()) {
    o.reason = no_scan_reason();
    o.status = Status::kDeviceUnavailable;
  } else {
    o.status = look_.look(map_, observation_, config_.localizer, motion, localizer_,
                          Span<algo::ParticleSnapshot>(final_samples_), &result_, &look_report_);
    o.ran_localizer = true;
    if (o.status != Status::kOk) o.reason = status_message(o.status);
    if (observation_.features.empty()) note_degraded("no camera features: the earlier samples and the scan");
  }
  if (o.status == Status::kOk) o.answer = algo::classify_answer(o.status, result_, &o.reason);
  count_answer(o.answer);
  continued_ = o.status == Status::kOk;
  keep_look(o, true);
  start_tracking(o.answer);  // as after a plain localize: a localized answer starts tracking
  write_answer(out, o, start_us);
  continued_ = false;
}

void LocalizationService::keep_look(const Outcome& o, bool continued) {
  has_suggestion_ = false;
  const bool kept =
      o.status == Status::kOk &&
      look_.keep(map_, result_, o.answer, o.ran_localizer ? &final_samples_[0] : nullptr, continued);
  if (!kept) {
    const char* why =
        o.answer == algo::PlaceAnswer::kLocalized ? "the last answer was localized: nothing to tell apart"
        : o.answer == algo::PlaceAnswer::kNotLocalized ? "the last answer named no place"
                                                       : "the looks are used up: localize afresh";
    drop_look(why);
    return;
  }
  look_has_odometry_ = odometry_at(board_->now_us(), &look_odometry_);
  double free_mm = algo::kLookDefaultFreeMm;
  if (request_.number("free_mm", &free_mm) != Status::kOk || !(free_mm >= algo::kLookMinFreeMm)) {
    free_mm = algo::kLookDefaultFreeMm;
  }
  if (free_mm > algo::kLookMaxMotionMm) free_mm = algo::kLookMaxMotionMm;
  suggestion_ = look_.suggest(map_, result_, observation_.scan_mm.span(), free_mm);
  has_suggestion_ = true;
}

void LocalizationService::write_look(JsonWriter& out) {
  out.key("look");
  out.begin_object();
  out.field_bool("continued", continued_);
  out.field_int("look", continued_ ? look_report_.look : 0);
  out.field_int("looks_left", look_.looks_left());
  out.key("motion");  // what the look moved the earlier samples by, in the robot frame at that answer
  if (continued_) {
    out.begin_object();
    out.field("x_mm", look_report_.motion.x_mm, 1);
    out.field("y_mm", look_report_.motion.y_mm, 1);
    out.field("theta_deg", algo::rad_to_deg(look_report_.motion.theta_rad), 2);
    out.field("source", look_motion_source_);
    out.end_object();
  } else {
    out.null();
  }
  out.begin_array("earlier");  // the earlier answer's places, moved, and what the new view made of them
  if (continued_) {
    for (const algo::LookPlace& p : look_report_.earlier) {
      out.begin_object();
      out.field("node", map_.node(p.node).name.text);
      out.field("x_mm", p.pose.x_mm, 1);
      out.field("y_mm", p.pose.y_mm, 1);
      out.field("theta_deg", algo::rad_to_deg(p.pose.theta_rad), 2);
      out.field("share", p.share, 3);
      out.field_bool("ruled_out", p.ruled_out);
      out.end_object();
    }
  }
  out.end_array();
  out.begin_array("ruled_out");
  if (continued_) {
    for (const algo::LookPlace& p : look_report_.earlier) {
      if (p.ruled_out) out.string(map_.node(p.node).name.text);
    }
  }
  out.end_array();
  out.end_object();
  write_suggestion(out);
}

void LocalizationService::write_suggestion(JsonWriter& out) {
  out.key("suggested_motion");
  if (!has_suggestion_) {
    out.null();
    return;
  }
  const algo::SuggestedMotion& m = suggestion_;
  const char* a = map_.node(m.node_a).name.text;
  const char* b = map_.node(m.node_b).name.text;
  if (m.verdict == algo::MotionVerdict::kSuggested) {
    std::snprintf(look_why_, sizeof look_why_,
                  "%u of %u expected ranges differ by more than %.0f mm between %s and %s there (%u here); "
                  "the path is free in the scan and in both maps",
                  static_cast<unsigned>(m.differing_rays), static_cast<unsigned>(m.rays),
                  static_cast<double>(algo::kLookRangeDiffMm), a, b,
                  static_cast<unsigned>(m.differing_rays_now));
  } else if (m.verdict == algo::MotionVerdict::kNoFreePath) {
    std::snprintf(look_why_, sizeof look_why_,
                  "no straight path is free in the scan and in the map around both %s and %s", a, b);
  } else if (m.verdict == algo::MotionVerdict::kNewView && !m.has_other) {
    std::snprintf(look_why_, sizeof look_why_,
                  "no other place to tell %s from: the longest free motion, for a new view of the objects",
                  a);
  } else if (m.verdict == algo::MotionVerdict::kNewView) {
    std::snprintf(look_why_, sizeof look_why_,
                  "no free motion makes the expected scans of %s and %s differ more than here (%u of %u "
                  "ranges): the longest free one, for a new view",
                  a, b, static_cast<unsigned>(m.differing_rays_now), static_cast<unsigned>(m.rays));
  } else {
    std::snprintf(look_why_, sizeof look_why_, "no other place to tell apart");
  }
  out.begin_object();
  out.field("verdict", algo::motion_verdict_name(m.verdict));
  if (m.verdict == algo::MotionVerdict::kSuggested || m.verdict == algo::MotionVerdict::kNewView) {
    out.field("x_mm", m.motion.x_mm, 1);  // robot frame at this answer: x ahead, y to the left
    out.field("y_mm", m.motion.y_mm, 1);
    out.field("theta_deg", algo::rad_to_deg(m.motion.theta_rad), 2);
    out.field("heading_deg", algo::rad_to_deg(m.heading_rad), 1);
    out.field("distance_mm", m.distance_mm, 1);
  }
  out.field("between", a);
  out.key("and");  // null: no other place, the motion is for a new view
  if (m.has_other) {
    out.string(b);
  } else {
    out.null();
  }
  out.field("why", look_why_);
  out.end_object();
}

}  // namespace hybridloc::firmware
