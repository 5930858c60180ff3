// LocalizationService's record mode (docs/firmware.md): record_start, record_node, record_stop,
// record_status, odom, the scans recorded between requests (idle) and the recorder's part of
// `health`. The file itself: Recorder (recorder.h).
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/firmware/service.h"

namespace hybridloc::firmware {
namespace {

// Why `name` is not a file name of the record directory, or nullptr.
const char* record_name_problem(const char* name) {
  const std::size_t n = std::strlen(name);
  if (n == 0) return "\"path\" is empty";
  if (n >= kRecordNameCapacity) return "\"path\" is longer than 63 bytes";
  if (std::strchr(name, '/') != nullptr)
    return "\"path\" must be a file name in the record directory (no '/')";
  if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) return "\"path\" must not be . or ..";
  return nullptr;
}

}  // namespace

void LocalizationService::idle() {
  if (!recorder_.recording()) return;
  // After a failed scan (a laser down: its read and recovery take up to seconds) the next ones wait,
  // so that requests are still answered while the lasers are down.
  if (idle_backoff_ > 0) {
    --idle_backoff_;
    return;
  }
  if (record_scan(false) == Status::kOk) return;
  recorder_.count_dropped();
  idle_backoff_ = kIdleBackoffCalls;
}

std::uint64_t LocalizationService::next_stamp_us() {
  while (board_->now_us() <= last_stamp_us_) board_->pump(1);
  last_stamp_us_ = board_->now_us();
  return last_stamp_us_;
}

bool LocalizationService::odometry_at(std::uint64_t stamp_us, hal::OdometryPose* out) const {
  const hal::Odometry* source = board_->odometry();
  if (source == nullptr) source = &odometry_;
  return source->pose_at(stamp_us, out) == Status::kOk;
}

const char* LocalizationService::odometry_source() const {
  if (board_->odometry() != nullptr) return "board";
  return odometry_.size() > 0 ? "odom command" : "none";
}

Status LocalizationService::record_scan(bool fresh, std::uint64_t* stamp_us) {
  HL_TRY(merged_scan(fresh, false));
  const std::uint64_t stamp = next_stamp_us();
  hal::OdometryPose pose;
  const bool has_pose = odometry_at(stamp, &pose);
  HL_TRY(recorder_.scan(merged_, stamp, has_pose ? &pose : nullptr));
  if (stamp_us != nullptr) *stamp_us = stamp;
  return Status::kOk;
}

void LocalizationService::record_start(JsonWriter& out) {
  const char* path = request_.string("path");
  if (path == nullptr) {
    error(out, "bad record_start", "needs a string \"path\" (a file name in the record directory)");
    return;
  }
  const char* problem = record_name_problem(path);
  const JsonField* images = request_.find("images");
  if (problem == nullptr && images != nullptr && images->kind != JsonValueKind::kBool) {
    problem = "\"images\" must be true or false";
  }
  if (problem == nullptr && recorder_.recording()) problem = "already recording (record_stop first)";
  if (problem != nullptr) {
    error(out, "bad record_start", problem);
    return;
  }
  if (!recorder_.attached()) {
    error(out, "record_start failed", "this program has no record directory");
    return;
  }
  idle_backoff_ = 0;
  if (recorder_.start(path, images == nullptr || images->boolean) != Status::kOk) {
    error(out, "record_start failed", recorder_.reason());
    return;
  }
  out.begin_object();
  out.field("status", "recording");
  out.field("path", recorder_.name());
  out.field_bool("images", recorder_.images_on());
  out.field("odometry", odometry_source());
  out.field_int("bytes", static_cast<std::int64_t>(recorder_.bytes()));
  out.end_object();
}

void LocalizationService::record_refused(JsonWriter& out, const char* detail) {
  if (recorder_.state() == RecordState::kFailed) {
    error(out, "recording failed", recorder_.reason());
  } else {
    error(out, "record_node failed", detail);
  }
}

void LocalizationService::record_node(JsonWriter& out) {
  const char* name = request_.string("name");
  if (name == nullptr || name[0] == '\0' || std::strlen(name) > hal::kCdrNodeNameCapacity) {
    error(out, "bad record_node", "needs a string \"name\" of 1 to 15 bytes");
    return;
  }
  if (!recorder_.recording()) {
    record_refused(out, "not recording (record_start first)");
    return;
  }
  const Result<std::uint32_t> station = recorder_.station_of(name);
  if (!station.ok()) {
    error(out, "bad record_node", "too many node names in one recording (64)");
    return;
  }
  degraded_.clear();
  views_taken_ = 0;
  std::uint64_t scan_stamp_us = 0;
  if (record_scan(true, &scan_stamp_us) != Status::kOk) {
    recorder_.count_dropped();
    record_refused(out, "no merged scan of every laser: the node is not recorded");
    return;
  }
  const std::uint32_t views_before = recorder_.views();
  sweep_records_ = true;
  sweep_node_ = name;
  sweep_station_ = station.value();
  sweep_features_ = 0;
  collect_features();  // the localize's sweep: record_view() at each view
  sweep_records_ = false;
  const std::uint32_t views = recorder_.views() - views_before;
  if (!recorder_.recording() ||
      recorder_.node_mark(scan_stamp_us, next_stamp_us(), name, station.value(), views) != Status::kOk) {
    record_refused(out, "the node mark could not be written");
    return;
  }
  out.begin_object();
  out.field("status", "recorded");
  out.field("node", name);
  out.field_int("station", station.value());
  out.field_int("views", views);
  out.field_int("features", sweep_features_);
  out.begin_array("degraded");
  for (const char* d : degraded_) out.string(d);
  out.end_array();
  out.key("recording");  // the counts of the whole recording so far
  out.begin_object();
  write_record_counts(out);
  out.end_object();
  out.end_object();
}

void LocalizationService::record_view(std::size_t k, double pan_rad, double tilt_rad) {
  if (!recorder_.recording()) return;
  const std::uint64_t stamp_us = next_stamp_us();
  const bool images = board_->feature_camera() == nullptr;  // the image path captured this view
  const algo::StereoCalibration geometry = images ? camera_.geometry() : board_->geometry().camera.rectified;
  Status s = recorder_.joints(stamp_us, pan_rad, tilt_rad);
  if (s == Status::kOk && images && recorder_.images_on()) {
    RecordImages pair;
    pair.left = &camera_.last_frame().left();
    pair.right = &camera_.last_frame().right();
    pair.geometry = geometry;
    s = recorder_.image_pair(stamp_us, pair);
  }
  RecordView v;
  v.stamp_us = stamp_us;
  v.node = sweep_node_;
  v.station = sweep_station_;
  v.view = static_cast<std::uint32_t>(k);
  v.pan_rad = pan_rad;
  v.tilt_rad = tilt_rad;
  v.features = Span<const algo::Feature>(view_features_.data(), view_features_.size());
  const Span<const algo::Keypoint> keypoints = camera_.keypoints();
  if (images && keypoint_of_.size() == view_features_.size()) {
    std::size_t n = 0;
    for (; n < keypoint_of_.size() && keypoint_of_[n] < keypoints.size(); ++n) {
      view_u_px_[n] = keypoints[keypoint_of_[n]].x_px;
      view_v_px_[n] = keypoints[keypoint_of_[n]].y_px;
      view_strength_[n] = keypoints[keypoint_of_[n]].response;
    }
    if (n == keypoint_of_.size()) {
      v.u_px = Span<const float>(view_u_px_, n);
      v.v_px = Span<const float>(view_v_px_, n);
      v.strength = Span<const float>(view_strength_, n);
    }
  }
  if (s == Status::kOk) s = recorder_.view_features(v, geometry, board_->geometry().camera.mount);
  if (s == Status::kOk) sweep_features_ += static_cast<std::uint32_t>(view_features_.size());
  if (s != Status::kOk && recorder_.recording()) recorder_.count_dropped();  // not written: encoding
}

void LocalizationService::record_stop(JsonWriter& out) {
  const RecordState before = recorder_.state();
  if (before != RecordState::kRecording && before != RecordState::kFailed) {
    error(out, "bad record_stop", "not recording");
    return;
  }
  const Status s = recorder_.stop();
  out.begin_object();
  out.field("status", s == Status::kOk ? "closed" : "failed");
  out.field("path", recorder_.name());
  out.field("reason", recorder_.reason());
  write_record_counts(out);
  out.end_object();
}

void LocalizationService::record_status(JsonWriter& out) {
  out.begin_object();
  out.field("status", "ok");
  out.field("state", record_state_name(recorder_.state()));
  out.field("path", recorder_.name());
  out.field("reason", recorder_.reason());
  out.field_bool("images", recorder_.images_on());
  out.field("odometry", odometry_source());
  write_record_counts(out);
  out.end_object();
}

void LocalizationService::write_record_counts(JsonWriter& out) {
  out.field_int("messages", static_cast<std::int64_t>(recorder_.messages()));
  out.field_int("bytes", static_cast<std::int64_t>(recorder_.bytes()));
  out.field_int("nodes", static_cast<std::int64_t>(recorder_.nodes()));
  out.field_int("views", recorder_.views());
  out.field_int("dropped", recorder_.dropped());
  out.key("topics");
  out.begin_object();
  for (std::size_t t = 0; t < kRecordTopicCount; ++t) {
    const RecordTopic topic = static_cast<RecordTopic>(t);
    out.field_int(record_topic_name(topic), static_cast<std::int64_t>(recorder_.topic_count(topic)));
  }
  out.end_object();
}

void LocalizationService::write_recorder(JsonWriter& out) {
  out.key("recorder");
  out.begin_object();
  out.field("state", record_state_name(recorder_.state()));
  out.field("path", recorder_.name());
  out.field("reason", recorder_.reason());
  out.field("odometry", odometry_source());
  write_record_counts(out);
  out.end_object();
}

void LocalizationService::odom(JsonWriter& out) {
  double x = 0.0, y = 0.0, theta_deg = 0.0, stamp = 0.0;
  if (request_.number("x_mm", &x) != Status::kOk || request_.number("y_mm", &y) != Status::kOk ||
      request_.number("theta_deg", &theta_deg) != Status::kOk) {
    error(out, "bad odom", "needs numbers x_mm, y_mm and theta_deg (and stamp_us)");
    return;
  }
  const Status st = request_.number("stamp_us", &stamp);
  if (st == Status::kEmptyInput) stamp = static_cast<double>(board_->now_us());
  if (st == Status::kInvalidArgument || !(stamp >= 0.0 && stamp < 9.0e15) || stamp != std::floor(stamp)) {
    error(out, "bad odom", "stamp_us must be a whole number of microseconds on the board's clock");
    return;
  }
  if (std::fabs(x) > 1e9 || std::fabs(y) > 1e9 || std::fabs(theta_deg) > 1e6) {
    error(out, "bad odom", "pose out of range");
    return;
  }
  hal::OdometryPose p;
  p.stamp_us = static_cast<std::uint64_t>(stamp);
  p.x_mm = x;
  p.y_mm = y;
  p.theta_rad = algo::wrap_angle_rad(algo::deg_to_rad(theta_deg));
  if (odometry_.push(p) != Status::kOk) {
    error(out, "bad odom", "stamp_us is older than the last pose");
    return;
  }
  if (recorder_.recording() && record_scan(true) != Status::kOk) recorder_.count_dropped();
  out.begin_object();
  out.field("status", "ok");
  out.field_int("stamp_us", static_cast<std::int64_t>(p.stamp_us));
  out.field_int("now_us", static_cast<std::int64_t>(board_->now_us()));
  out.field_int("poses", static_cast<std::int64_t>(odometry_.size()));
  out.field("source", odometry_source());  // what recordings use
  out.end_object();
}

}  // namespace hybridloc::firmware
