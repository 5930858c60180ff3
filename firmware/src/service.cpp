// LocalizationService: boot, the request loop's dispatch, one localization and the health report.
#include "hybridloc/firmware/service.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/algo/answer_covariance.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/base/math.h"

namespace hybridloc::firmware {
namespace {

void copy_text(char* dst, std::size_t capacity, const char* src) {
  if (capacity == 0) return;
  std::snprintf(dst, capacity, "%s", src != nullptr ? src : "");
}

}  // namespace

void LocalizationService::boot(Board& board, const ServiceConfig& config, const char* map_name,
                               Span<const std::uint8_t> map_image, const char* map_error,
                               const CameraFiles& camera) {
  board_ = &board;
  config_ = config;
  merger_ = hal::ScanMerger(board.geometry().lasers);
  copy_text(map_name_, sizeof map_name_, map_name);
  map_loaded_ = false;
  map_bytes_ = static_cast<std::uint32_t>(map_image.size());
  if (map_error != nullptr && map_error[0] != '\0') {
    copy_text(map_reason_, sizeof map_reason_, map_error);
  } else if (decoder_.decode(map_image, &map_) != Status::kOk) {
    std::snprintf(map_reason_, sizeof map_reason_, "map image refused: %s", decoder_.reason());
  } else {
    map_loaded_ = true;
    map_reason_[0] = '\0';
  }
  make_laser_notes();
  if (board.start() != Status::kOk) return;  // every answer will say why (health: board message)
  for (std::size_t u = 0; u < laser_count(); ++u) {
    hal::LaserScanner* l = board.laser(u);
    if (l != nullptr) laser_ok_[u] = l->start() == Status::kOk;
  }
  if (hal::StereoCamera* cam = board.camera()) {
    (void)cam->start();
    if (board.feature_camera() == nullptr) {
      CameraSetup setup = board.geometry().camera;
      setup.directions = board.geometry().directions;
      if (camera.eigenspace_error != nullptr && camera.eigenspace_error[0] != '\0') {
        copy_text(camera_reason_, sizeof camera_reason_, camera.eigenspace_error);
      } else if (setup.rectified.focal_px <= 0.0 && camera.calibration_error != nullptr &&
                 camera.calibration_error[0] != '\0') {
        copy_text(camera_reason_, sizeof camera_reason_, camera.calibration_error);
      } else if (camera_.init(camera.eigenspace, camera.calibration, setup) != Status::kOk) {
        copy_text(camera_reason_, sizeof camera_reason_, camera_.reason());
      }
    }
  }
  start_pan_tilt();
}

void LocalizationService::start_pan_tilt() {
  hal::PanTilt* pt = board_->pan_tilt();
  if (pt == nullptr) return;
  if (pt->enable() != Status::kOk) return;
  const std::uint64_t deadline_us =
      board_->now_us() + static_cast<std::uint64_t>(config_.enable_timeout_ms) * 1000u;
  while (pt->busy() && board_->now_us() < deadline_us) board_->pump(1);
  if (pt->status().state == hal::PanTiltState::kReady) (void)pt->home();
  while (pt->busy() && board_->now_us() < deadline_us) board_->pump(1);
}

void LocalizationService::handle(Span<const char> line, JsonWriter& out) {
  ++counters_.requests;
  out.reset();
  const Status s = request_.parse(line);
  if (s != Status::kOk) {
    ++counters_.malformed;
    error(out, "malformed request", request_.reason());
  } else {
    answer(out);
  }
  if (out.overflowed()) {
    ++counters_.answers_too_long;
    out.reset();
    error(out, "answer too long", "the answer did not fit kAnswerMaxBytes");
  }
}

void LocalizationService::refuse_too_long(JsonWriter& out) {
  ++counters_.requests;
  ++counters_.malformed;
  out.reset();
  error(out, "malformed request", "request line too long");
}

void LocalizationService::answer(JsonWriter& out) {
  const char* cmd = request_.string("cmd");
  if (cmd == nullptr) {
    ++counters_.malformed;
    error(out, "malformed request", "no \"cmd\" string");
  } else if (std::strcmp(cmd, "localize") == 0) {
    localize(out);
  } else if (std::strcmp(cmd, "track") == 0) {
    track(out);
  } else if (std::strcmp(cmd, "health") == 0) {
    health(out);
  } else if (std::strcmp(cmd, "stop") == 0) {
    stop_ = true;
    drop_look("the state was dropped by stop");
    out.begin_object();
    out.field("status", "stopping");
    out.end_object();
  } else if (std::strcmp(cmd, "sim_place") == 0) {
    sim_place(out);
  } else if (std::strcmp(cmd, "sim_fault") == 0) {
    sim_fault(out);
  } else if (std::strcmp(cmd, "replay_goto") == 0) {
    replay_goto(out);
  } else if (std::strcmp(cmd, "record_start") == 0) {
    record_start(out);
  } else if (std::strcmp(cmd, "record_node") == 0) {
    record_node(out);
  } else if (std::strcmp(cmd, "record_stop") == 0) {
    record_stop(out);
  } else if (std::strcmp(cmd, "record_status") == 0) {
    record_status(out);
  } else if (std::strcmp(cmd, "odom") == 0) {
    odom(out);
  } else {
    ++counters_.unknown;
    error(out, "unknown command", cmd);
  }
}

void LocalizationService::error(JsonWriter& out, const char* what, const char* detail) {
  char text[kRequestValueCapacity + 64];
  std::snprintf(text, sizeof text, "%s: %s", what, detail);
  out.begin_object();
  out.field("status", "error");
  out.field("error", text);
  out.end_object();
}

void LocalizationService::sim_place(JsonWriter& out) {
  double x = 0.0, y = 0.0, theta_deg = 0.0;
  if (request_.number("x_mm", &x) != Status::kOk || request_.number("y_mm", &y) != Status::kOk ||
      request_.number("theta_deg", &theta_deg) != Status::kOk) {
    error(out, "bad sim_place", "needs numbers x_mm, y_mm and theta_deg");
    return;
  }
  SimControls* sim = board_->sim_controls();
  if (sim == nullptr) {
    error(out, "bad sim_place", "only the sim board has a simulated robot");
    return;
  }
  if (std::fabs(x) > 1e7 || std::fabs(y) > 1e7 || std::fabs(theta_deg) > 1e6) {
    error(out, "bad sim_place", "pose out of range");
    return;
  }
  const Status s = sim->place_robot(x, y, algo::deg_to_rad(theta_deg));
  if (s != Status::kOk) {
    error(out, "bad sim_place", board_->message()[0] != '\0' ? board_->message() : status_message(s));
    return;
  }
  if (recorder_.recording() && record_scan(true) != Status::kOk) recorder_.count_dropped();
  out.begin_object();
  out.field("status", "placed");
  out.field("x_mm", x, 1);
  out.field("y_mm", y, 1);
  out.field("theta_deg", theta_deg, 2);
  out.end_object();
}

void LocalizationService::sim_fault(JsonWriter& out) {
  const char* fault = request_.string("fault");
  if (fault == nullptr) {
    error(out, "bad sim_fault", "needs a string \"fault\"");
    return;
  }
  SimControls* sim = board_->sim_controls();
  if (sim == nullptr) {
    error(out, "bad sim_fault", "only the sim board has simulated devices");
    return;
  }
  if (sim->inject_fault(fault) != Status::kOk) {
    error(out, "bad sim_fault", fault);
    return;
  }
  out.begin_object();
  out.field("status", "injected");
  out.field("fault", fault);
  out.end_object();
}

// The replay board stands at a recorded node point or station: its devices deliver what was recorded
// there.
void LocalizationService::replay_goto(JsonWriter& out) {
  const char* node = request_.string("node");
  double station = 0.0;
  const Status st = request_.number("station", &station);
  if (node == nullptr || (st != Status::kOk && st != Status::kEmptyInput) || !(station >= 0.0) ||
      station > 65535.0 || station != std::floor(station)) {
    error(out, "bad replay_goto", "needs a string \"node\" and optionally an integer \"station\" >= 0");
    return;
  }
  ReplayControls* replay = board_->replay_controls();
  if (replay == nullptr) {
    error(out, "bad replay_goto", "only the replay board replays a recording");
    return;
  }
  ReplayMark mark;
  const Status s = replay->goto_mark(node, static_cast<std::uint32_t>(station), &mark);
  if (s != Status::kOk) {
    error(out, "bad replay_goto", board_->message()[0] != '\0' ? board_->message() : status_message(s));
    return;
  }
  out.begin_object();
  out.field("status", "at_mark");
  out.field("node", mark.node);
  out.field_int("station", mark.station);
  out.field_int("stations", mark.stations);
  out.field_int("views", mark.views);
  out.field_int("scan_points", mark.scan_points);
  out.field_int("stamp_us", static_cast<std::int64_t>(mark.stamp_ns / 1000u));
  out.end_object();
}

void LocalizationService::note_degraded(const char* what) {
  for (const char* d : degraded_) {
    if (std::strcmp(d, what) == 0) return;
  }
  (void)degraded_.push_back(what);
}

Status LocalizationService::latest_scan(hal::LaserScanner& laser, hal::LaserScan* scan) {
  // The newest scan buffered (a failed read leaves *scan as it was), or the next one.
  bool got = false;
  for (std::size_t i = 0; i < kMaxStaleScans; ++i) {
    if (laser.read_scan(scan, 1) != Status::kOk) break;
    got = true;
  }
  return got ? Status::kOk : laser.read_scan(scan, config_.laser_timeout_ms);
}

Status LocalizationService::fresh_scan(hal::LaserScanner& laser, hal::LaserScan* scan) {
  // Scans queue up in the serial line while nobody reads: drop what is buffered, then skip one scan
  // (it may have been measured before the request), and keep the next.
  for (std::size_t i = 0; i < kMaxStaleScans; ++i) {
    if (laser.read_scan(scan, 1) != Status::kOk) break;
  }
  HL_TRY(laser.read_scan(scan, config_.laser_timeout_ms));
  return laser.read_scan(scan, config_.laser_timeout_ms);
}

std::size_t LocalizationService::laser_count() const {
  const std::size_t n = board_->geometry().lasers.count;
  return n < kMaxLasers ? n : kMaxLasers;
}

void LocalizationService::make_laser_notes() {
  const std::size_t n = laser_count();
  for (std::size_t u = 0; u < n; ++u) {
    char others[kLaserNoteCapacity] = {};
    std::size_t used = 0;
    for (std::size_t v = 0; v < n && used < sizeof others; ++v) {
      if (v == u) continue;
      const int w =
          std::snprintf(others + used, sizeof others - used, "%s%s", used > 0 ? ", " : "", kLaserNames[v]);
      if (w > 0) used += static_cast<std::size_t>(w);
    }
    std::snprintf(laser_only_note_[u], kLaserNoteCapacity, "%s down: %s scan only", others, kLaserViews[u]);
  }
}

std::size_t LocalizationService::read_lasers(bool (&got)[kMaxLasers], bool fresh) {
  std::size_t read = 0;
  for (std::size_t u = 0; u < laser_count(); ++u) {
    got[u] = false;
    hal::LaserScanner* l = board_->laser(u);
    if (l == nullptr) continue;
    Status s = fresh ? fresh_scan(*l, &scans_[u]) : latest_scan(*l, &scans_[u]);
    if (s != Status::kOk) {
      ++counters_.scans_failed;
      // Recovery: re-initialize (after silence) or reopen (after an unplug), then try again.
      if (l->start() == Status::kOk) s = fresh_scan(*l, &scans_[u]);
    }
    got[u] = s == Status::kOk;
    laser_ok_[u] = got[u];
    if (got[u]) ++read;
  }
  return read;
}

Status LocalizationService::merge_all() {
  const std::size_t n = laser_count();
  const hal::LaserScan* scans[kMaxLasers] = {};
  for (std::size_t u = 0; u < n; ++u) scans[u] = &scans_[u];
  const Span<const hal::LaserScan* const> all(scans, n);
  Status s = merger_.merge(all, &merged_);
  // Stamps too far apart (the units were read one after the other): read the oldest unit again.
  for (std::size_t attempt = 0; s == Status::kOutOfRange && attempt < kMaxSkewRereads; ++attempt) {
    std::size_t older = 0;
    for (std::size_t u = 1; u < n; ++u) {
      if (scans_[u].stamp_us <= scans_[older].stamp_us) older = u;
    }
    if (board_->laser(older)->read_scan(&scans_[older], config_.laser_timeout_ms) != Status::kOk) break;
    s = merger_.merge(all, &merged_);
  }
  if (s == Status::kOutOfRange) ++counters_.scans_skewed;
  return s;
}

void LocalizationService::collect_scan() {
  if (merged_scan(true, true) != Status::kOk) return;
  for (const hal::MergedPoint& p : merged_.points) {
    if (observation_.scan_mm.push_back(algo::Point2{p.x_mm, p.y_mm}) != Status::kOk) break;
  }
}

Status LocalizationService::merged_scan(bool fresh, bool allow_single) {
  bool got[kMaxLasers] = {};
  const std::size_t read = read_lasers(got, fresh);
  merged_.points.clear();
  Status s = Status::kEmptyInput;
  if (read == laser_count() && read > 0) s = merge_all();
  if (s != Status::kOk && read > 0 && allow_single) {
    // One unit alone: the first that gave a scan.
    std::uint8_t unit = 0;
    while (!got[unit]) ++unit;
    s = merger_.single(scans_[unit], unit, &merged_);
    note_degraded(laser_only_note_[unit]);
  }
  return s;
}

std::uint64_t LocalizationService::begin_localization() {
  ++counters_.localizations;
  const std::uint64_t start_us = board_->now_us();
  cpu_start_us_ = cpu_clock_ != nullptr ? cpu_clock_() : 0;
  sim_cpu_start_us_ = board_->simulated_cpu_us();
  degraded_.clear();
  views_taken_ = 0;
  observation_.features.clear();
  observation_.scan_mm.clear();
  return start_us;
}

const char* LocalizationService::no_scan_reason() const {
  const std::size_t n = laser_count();
  return n == 2   ? "no laser scan: both lasers are down"
         : n == 1 ? "no laser scan: the laser is down"
                  : "no laser scan: every laser is down";
}

void LocalizationService::localize(JsonWriter& out) {
  if (!begin_sweep(out)) return;  // a bad "sweep" is refused (service_sweep.cpp)
  if (continues()) {
    localize_continue(out);
    return;
  }
  const std::uint64_t start_us = begin_localization();
  Outcome o;
  if (!map_loaded_) {
    o.reason = map_reason_;
    o.status = Status::kMapNotFinalized;
  } else {
    collect();
    // A sweep cut short answered already: the localizer ran on what it saw (service_sweep.cpp).
    o = sweep_.decided ? sweep_.outcome : run_localizer();
  }
  // Not localized: `reason` already says why (no map, no scan, the localizer's refusal).
  if (o.status == Status::kOk) o.answer = algo::classify_answer(o.status, result_, &o.reason);
  count_answer(o.answer);
  keep_look(o, false);
  start_tracking(o.answer);  // a localized answer starts tracking; any other stops it
  write_answer(out, o, start_us);
}

void LocalizationService::collect() {
  collect_scan();
  collect_features();
}

LocalizationService::Outcome LocalizationService::run_localizer() {
  Outcome o;
  if (observation_.scan_mm.empty()) {
    o.reason = no_scan_reason();
    o.status = Status::kDeviceUnavailable;
    return o;
  }
  // Recognition, or the laser alone over every node when there is nothing to recognize. A
  // laser-only answer stands only when it is clear-cut (place_answer.h).
  algo::Localizer::Fallback fallback = algo::Localizer::Fallback::kNone;
  o.status =
      localizer_.localize_with_fallback(map_, observation_, config_.localizer,
                                        Span<algo::ParticleSnapshot>(final_samples_), &result_, &fallback);
  o.ran_localizer = true;
  if (o.status != Status::kOk) o.reason = status_message(o.status);
  if (fallback == algo::Localizer::Fallback::kNoFeatures) {
    note_degraded("laser-only global localization over all nodes");
  }
  return o;
}

void LocalizationService::count_answer(algo::PlaceAnswer answer) {
  if (answer == algo::PlaceAnswer::kLocalized) {
    ++counters_.localized;
  } else if (answer == algo::PlaceAnswer::kAmbiguous) {
    ++counters_.ambiguous;
  } else {
    ++counters_.not_localized;
  }
}

std::uint64_t LocalizationService::cpu_used_us() const {
  if (cpu_clock_ == nullptr) return 0;
  const std::uint64_t used = cpu_clock_() - cpu_start_us_;
  const std::uint64_t simulated = board_->simulated_cpu_us() - sim_cpu_start_us_;
  return simulated < used ? used - simulated : 0;
}

void LocalizationService::write_answer(JsonWriter& out, const Outcome& o, std::uint64_t start_us) {
  out.begin_object();
  out.field("status", algo::place_answer_name(o.answer));
  out.field("reason", o.reason);
  if (o.status == Status::kOk && o.answer != algo::PlaceAnswer::kNotLocalized) {
    write_place(out);  // not_localized names no place
  }
  out.begin_array("recognized");  // the labels of the objects recognized in the scene
  if (o.ran_localizer) {
    for (const algo::Label& l : result_.recognized) out.string(l.text);
  }
  out.end_array();
  write_candidates(out, o.ran_localizer);
  out.begin_array("degraded");
  for (const char* d : degraded_) out.string(d);
  out.end_array();
  write_look(out);
  out.field_int("views", views_taken_);
  out.field_int("views_planned", sweep_.planned);   // the directions of a whole sweep
  out.field_bool("stopped_early", sweep_.decided);  // the sweep was cut short: the answer was decided
  out.field_int("scene_features", static_cast<std::int64_t>(observation_.features.size()));
  out.field_int("scan_points", static_cast<std::int64_t>(observation_.scan_mm.size()));
  // The robot's time (the board's clock from the request to the answer) and the CPU time apart.
  const double robot_ms = static_cast<double>(board_->now_us() - start_us) / 1000.0;
  out.field("ms", robot_ms, 1);
  out.field("robot_ms", robot_ms, 1);
  out.key("cpu_ms");
  if (cpu_clock_ != nullptr) {
    out.number(static_cast<double>(cpu_used_us()) / 1000.0, 1);
  } else {
    out.null();
  }
  out.end_object();
}

void LocalizationService::write_place(JsonWriter& out) {
  const algo::MapNode& node = map_.node(result_.node);
  const algo::Pose2 m = algo::compose(node.pose_in_map, result_.pose);
  out.field("node", node.name.text);
  out.field("x_mm", result_.pose.x_mm, 1);
  out.field("y_mm", result_.pose.y_mm, 1);
  out.field("theta_deg", algo::rad_to_deg(result_.pose.theta_rad), 2);
  out.field("map_x_mm", m.x_mm, 1);
  out.field("map_y_mm", m.y_mm, 1);
  out.field("map_theta_deg", algo::rad_to_deg(m.theta_rad), 2);
  write_covariance(out);
  out.field("confidence", result_.confidence, 3);
  out.field_bool("converged", result_.converged);
  out.field_bool("handed_over", result_.handed_over);
  if (result_.laser_only) out.field("runner_up_ratio", result_.runner_up_ratio, 3);
  // The other place an `ambiguous` answer could not rule out (the first veto that fired and named
  // one: unique objects that put the robot there, a look-alike layout), null when there is none.
  out.key("other_place");
  if (result_.has_other_place) {
    out.string(map_.node(result_.other_place).name.text);
  } else {
    out.null();
  }
}

// Weighted covariance of the final samples (mm, mm, rad), row-major, in the chosen node's frame, as
// the localizer computed it (LocalizationResult::covariance).
void LocalizationService::write_covariance(JsonWriter& out) {
  const algo::AnswerCovariance& cov = result_.covariance;
  out.begin_array("covariance");
  for (int i = 0; i < 9; ++i) {
    if (cov.valid) {
      out.number(cov.values[i], i % 4 == 0 && i != 8 ? 1 : 6);
    } else {
      out.null();
    }
  }
  out.end_array();
}

void LocalizationService::write_candidates(JsonWriter& out, bool ran_localizer) {
  out.begin_array("candidates");
  if (ran_localizer) {
    for (const algo::CandidateReport& c : result_.candidates) {
      out.begin_object();
      out.field("node", map_.node(c.node).name.text);
      out.field_int("common_objects", static_cast<std::int64_t>(c.common_objects.size()));
      out.key("vicinity");
      if (c.has_vicinity) {
        out.number(c.vicinity_probability, 3);
      } else {
        out.null();
      }
      out.field_bool("candidate", c.candidate);
      out.field_int("matched_points", c.matched_points);
      // The coarse pose (stage 2) in the node's frame, when one was fitted.
      out.key("coarse");
      if (c.candidate && c.coarse_status == Status::kOk && !result_.laser_only) {
        const algo::Pose2 p = c.coarse.planar();
        out.begin_object();
        out.field("x_mm", p.x_mm, 1);
        out.field("y_mm", p.y_mm, 1);
        out.field("theta_deg", algo::rad_to_deg(p.theta_rad), 2);
        out.end_object();
      } else {
        out.null();
      }
      out.end_object();
    }
  }
  out.end_array();
}

void LocalizationService::health(JsonWriter& out) {
  out.begin_object();
  out.field("status", "ok");
  out.field("board", board_->name());
  out.field("board_message", board_->message());
  out.key("map");
  out.begin_object();
  out.field("file", map_name_);
  out.field_bool("loaded", map_loaded_);
  out.field("reason", map_reason_);
  out.field_int("bytes", map_bytes_);
  out.field_int("format_version", decoder_.info().format_version);
  out.field_int("nodes", map_loaded_ ? static_cast<std::int64_t>(map_.node_count()) : 0);
  out.field_int("objects", map_loaded_ ? static_cast<std::int64_t>(map_.object_count()) : 0);
  out.end_object();
  write_devices(out);
  write_counters(out);
  write_recorder(out);
  out.key("allocations_after_boot");
  if (allocation_probe_ != nullptr) {
    out.integer(static_cast<std::int64_t>(allocation_probe_()));
  } else {
    out.null();
  }
  out.end_object();
}

void LocalizationService::write_devices(JsonWriter& out) {
  out.key("devices");
  out.begin_object();
  out.key("pan_tilt");
  out.begin_object();
  if (hal::PanTilt* pt = board_->pan_tilt()) {
    const hal::PanTiltStatus& st = pt->status();
    out.field("state", hal::pan_tilt_state_name(st.state));
    out.field("error", status_message(st.error));
    out.field("message", st.message);
    out.field("pan_deg", algo::rad_to_deg(st.axes[0].position_rad), 2);
    out.field("tilt_deg", algo::rad_to_deg(st.axes[1].position_rad), 2);
    out.field_int("moves_done", st.counters.moves_done);
    out.field_int("moves_failed", st.counters.moves_failed);
    out.field_int("reboots", st.counters.reboots);
    out.field_int("heartbeat_losses", st.counters.heartbeat_losses);
    out.field_int("sdo_timeouts", st.counters.sdo_timeouts);
    out.field_int("bus_offs", st.counters.bus_offs);
  } else {
    out.field("state", "absent");
  }
  out.end_object();
  for (std::size_t u = 0; u < laser_count(); ++u) {
    out.key(kLaserNames[u]);
    out.begin_object();
    if (hal::LaserScanner* l = board_->laser(u)) {
      out.field("state", laser_ok_[u] ? "ok" : "down");
      out.field("error", status_message(l->status()));
    } else {
      out.field("state", "absent");
    }
    out.end_object();
  }
  write_camera(out);
  out.end_object();
}

void LocalizationService::write_camera(JsonWriter& out) {
  out.key("camera");
  out.begin_object();
  if (hal::StereoCamera* cam = board_->camera()) {
    const hal::CameraCounters& c = cam->counters();
    out.field("state", cam->started() ? "started" : "stopped");
    out.field("error", status_message(c.last_error));
    out.field_int("frames", c.frames);
    out.field_int("timeouts", c.timeouts);
    out.field_int("unplugs", c.unplugs);
    if (board_->feature_camera() == nullptr) {
      const CameraPipelineCounters& p = camera_.counters();
      out.field("pipeline", camera_.ready() ? "ready" : "not ready");
      out.field("pipeline_reason", camera_.ready() ? "" : camera_reason_);
      out.field("rectified_by", camera_.rectifies() ? "calibration" : "camera");
      out.field_int("frames_used", p.frames);
      out.field_int("capture_errors", p.capture_errors);
      out.field_int("refused_frames", p.refused_frames);
      out.field_int("last_view_keypoints", p.keypoints);
      out.field_int("last_view_features", p.features);
    }
  } else {
    out.field("state", board_->feature_camera() != nullptr ? "feature-level" : "absent");
  }
  out.end_object();
}

void LocalizationService::write_counters(JsonWriter& out) {
  out.key("counters");
  out.begin_object();
  out.field_int("requests", counters_.requests);
  out.field_int("malformed", counters_.malformed);
  out.field_int("unknown", counters_.unknown);
  out.field_int("localizations", counters_.localizations);
  out.field_int("localized", counters_.localized);
  out.field_int("ambiguous", counters_.ambiguous);
  out.field_int("not_localized", counters_.not_localized);
  out.field_int("views_failed", counters_.views_failed);
  out.field_int("moves_repeated", counters_.moves_repeated);
  out.field_int("scans_failed", counters_.scans_failed);
  out.field_int("scans_skewed", counters_.scans_skewed);
  out.field_int("features_dropped", counters_.features_dropped);
  out.field_int("track_updates", counters_.track_updates);
  out.field_int("track_lost", counters_.track_lost);
  out.field_int("answers_too_long", counters_.answers_too_long);
  out.field_int("map_refusals", decoder_.refusal_count());
  const ChannelCounters ch = channel_counters_ != nullptr ? *channel_counters_ : ChannelCounters();
  out.field_int("clients_accepted", ch.clients_accepted);
  out.field_int("clients_refused_full", ch.clients_refused_full);
  out.field_int("clients_refused_peer", ch.clients_refused_peer);
  out.field_int("clients_dropped_idle", ch.clients_dropped_idle);
  out.field_int("clients_dropped_slow_line", ch.clients_dropped_slow_line);
  out.field_int("clients_dropped_unread", ch.clients_dropped_unread);
  out.end_object();
}

}  // namespace hybridloc::firmware
