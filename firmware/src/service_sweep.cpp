// LocalizationService: the camera sweep of one localization (docs/firmware.md, "The sweep: ordered,
// overlapped, cut short"). The directions are taken in the order of least travel from where the mount
// stands; after each view the next move is started before the view just taken is computed, and the
// sweep stops as soon as the answer is decided: two answers in a row, each from the views so far, are
// `localized` at the same node and place (kSweepAgreeMm, kSweepAgreeRad), the last one's recognition
// decisive (recognition_decisive()), with at least kSweepMinViews views; a view that may decide is
// decided before the mount moves on. Recording a node (record_node) keeps the old sweep: direction 0, 1,
// ..., every view, one after the other; so does "sweep":"full".
#include <cmath>
#include <cstring>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/base/math.h"
#include "hybridloc/firmware/service.h"

namespace hybridloc::firmware {

std::size_t LocalizationService::plan_sweep(bool ordered, double (&pan_rad)[kMaxViewDirections]) const {
  const BoardGeometry& g = board_->geometry();
  const std::size_t n =
      g.directions == 0 ? 1 : (g.directions > kMaxViewDirections ? kMaxViewDirections : g.directions);
  double by_direction[kMaxViewDirections] = {};
  for (std::size_t k = 0; k < n; ++k) {
    double pan = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
    while (pan >= config_.pan_min_rad + 2.0 * kPi) pan -= 2.0 * kPi;
    while (pan < config_.pan_min_rad) pan += 2.0 * kPi;
    by_direction[k] = pan;
  }
  const hal::PanTilt* pt = board_->pan_tilt();
  if (!ordered || pt == nullptr) {
    for (std::size_t k = 0; k < n; ++k) pan_rad[k] = by_direction[k];
    return n;
  }
  // Sorted by angle (the mount turns within its limits, never across the wrap): from the direction
  // nearest to the mount, on to the nearer end, then back along the other side: the least travel for
  // the whole sweep (a sweep that ran through ends at an end, and the next one is one pass). When the
  // nearer end is too close for the views a sweep needs at least (kSweepMinViews in a row, one step
  // apart), the other side first.
  double sorted[kMaxViewDirections] = {};
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t at = k;
    while (at > 0 && sorted[at - 1] > by_direction[k]) {
      sorted[at] = sorted[at - 1];
      --at;
    }
    sorted[at] = by_direction[k];
  }
  const double now = pt->status().axes[0].position_rad;
  std::size_t start = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (std::fabs(sorted[k] - now) < std::fabs(sorted[start] - now)) start = k;
  }
  const std::size_t below = start, above = n - 1 - start;
  const std::size_t row = kSweepMinViews - 1;  // directions after the first for the fewest views
  const bool up_first = (above < below && above >= row) || (above >= below && below < row && above >= row);
  std::size_t used = 0;
  pan_rad[used++] = sorted[start];
  if (up_first) {
    for (std::size_t k = start + 1; k < n; ++k) pan_rad[used++] = sorted[k];
    for (std::size_t k = start; k-- > 0;) pan_rad[used++] = sorted[k];
  } else {
    for (std::size_t k = start; k-- > 0;) pan_rad[used++] = sorted[k];
    for (std::size_t k = start + 1; k < n; ++k) pan_rad[used++] = sorted[k];
  }
  return used;
}

Status LocalizationService::start_move(double pan_rad, double tilt_rad) {
  hal::PanTilt& pt = *board_->pan_tilt();
  const double from_rad = pt.status().axes[0].position_rad;
  sweep_.move_started_us = board_->now_us();
  sweep_.moves_failed_before = pt.status().counters.moves_failed;
  HL_TRY(pt.move_to(pan_rad, tilt_rad));
  // The set point goes to the drive over a few bus exchanges: pump until the axis is under way, so
  // that it moves while the view just taken is computed.
  const std::uint64_t until_us = board_->now_us() + static_cast<std::uint64_t>(kMoveStartMaxMs) * 1000u;
  while (pt.busy() && board_->now_us() < until_us &&
         std::fabs(pt.status().axes[0].position_rad - from_rad) < kMoveStartedRad) {
    board_->pump(1);
  }
  return Status::kOk;
}

Status LocalizationService::finish_move(double pan_rad, double tilt_rad) {
  hal::PanTilt& pt = *board_->pan_tilt();
  const std::uint64_t deadline_us =
      sweep_.move_started_us + static_cast<std::uint64_t>(config_.move_timeout_ms) * 1000u;
  while (pt.busy()) {
    if (board_->now_us() >= deadline_us) return Status::kTimeout;
    board_->pump(1);
  }
  // A drive that faulted or rebooted during the move may be back up already (auto recovery): the
  // move counts as failed all the same.
  if (pt.status().counters.moves_failed != sweep_.moves_failed_before) return Status::kDeviceFault;
  if (pt.status().state != hal::PanTiltState::kReady) {
    return pt.status().error != Status::kOk ? pt.status().error : Status::kDeviceFault;
  }
  const std::uint64_t settled_us = board_->now_us() + static_cast<std::uint64_t>(config_.settle_ms) * 1000u;
  while (board_->now_us() < settled_us) board_->pump(1);
  // The read-back after settling must be where we asked.
  if (std::fabs(algo::wrap_angle_rad(pt.status().axes[0].position_rad - pan_rad)) > kReachedToleranceRad ||
      std::fabs(pt.status().axes[1].position_rad - tilt_rad) > kReachedToleranceRad) {
    return Status::kDeviceFault;
  }
  return Status::kOk;
}

Status LocalizationService::move_and_settle(double pan_rad, double tilt_rad) {
  HL_TRY(start_move(pan_rad, tilt_rad));
  return finish_move(pan_rad, tilt_rad);
}

void LocalizationService::wait_move_end() {
  hal::PanTilt& pt = *board_->pan_tilt();
  const std::uint64_t deadline_us =
      sweep_.move_started_us + static_cast<std::uint64_t>(config_.move_timeout_ms) * 1000u;
  while (pt.busy() && board_->now_us() < deadline_us) board_->pump(1);
}

bool LocalizationService::reach_direction(double pan_rad, bool started) {
  hal::PanTilt* pt = board_->pan_tilt();
  const double tilt_rad = board_->geometry().tilt_rad;
  Status s = Status::kOk;
  if (started) {
    s = finish_move(pan_rad, tilt_rad);
  } else {
    // Standing at the direction already (the last sweep ended there): nothing to move or settle (the
    // old sweep, "full" and record_node's, moves and settles all the same).
    const hal::PanTiltStatus& st = pt->status();
    if (sweep_.fast && !sweep_records_ &&
        std::fabs(algo::wrap_angle_rad(st.axes[0].position_rad - pan_rad)) <= kReachedToleranceRad &&
        std::fabs(st.axes[1].position_rad - tilt_rad) <= kReachedToleranceRad && !pt->busy()) {
      return true;
    }
    s = move_and_settle(pan_rad, tilt_rad);
  }
  if (s == Status::kOk) return true;
  // Once more: a rebooted or reset drive is brought up again by the mount's own recovery.
  ++counters_.moves_repeated;
  const std::uint64_t deadline_us =
      board_->now_us() + static_cast<std::uint64_t>(config_.enable_timeout_ms) * 1000u;
  while (pt->status().state != hal::PanTiltState::kReady && board_->now_us() < deadline_us) board_->pump(1);
  if (pt->status().state == hal::PanTiltState::kReady && move_and_settle(pan_rad, tilt_rad) == Status::kOk) {
    note_degraded("pan/tilt: a move failed during the sweep and was repeated");
    return true;
  }
  note_degraded("pan/tilt failed during the sweep: the directions reached so far");
  return false;
}

Status LocalizationService::capture_view(FeatureCamera* fc, double pan_rad, double tilt_rad) {
  view_features_.clear();
  keypoint_of_.clear();
  if (fc != nullptr) return fc->features(pan_rad, tilt_rad, view_features_);
  return camera_.capture(*board_->camera(), config_.capture_timeout_ms);
}

Status LocalizationService::extract_view(FeatureCamera* fc, double pan_rad, double tilt_rad) {
  if (fc != nullptr) return Status::kOk;  // the feature-level camera delivered its features already
  return camera_.extract(pan_rad, tilt_rad, view_features_, sweep_records_ ? &keypoint_of_ : nullptr);
}

void LocalizationService::take_view_features() {
  for (const algo::Feature& f : view_features_) {
    if (observation_.features.push_back(f) != Status::kOk) ++counters_.features_dropped;
  }
}

void LocalizationService::collect_features() {
  FeatureCamera* fc = board_->feature_camera();
  hal::PanTilt* pt = board_->pan_tilt();
  if (fc == nullptr && board_->camera() == nullptr) {
    note_degraded("camera absent: no camera features");
    return;
  }
  if (fc == nullptr && !camera_.ready()) {
    note_degraded(camera_reason_[0] != '\0' ? camera_reason_ : "camera path not ready");
    return;
  }
  if (pt != nullptr && pt->status().state != hal::PanTiltState::kReady) start_pan_tilt();  // recovery
  bool mount_ok = pt != nullptr && pt->status().state == hal::PanTiltState::kReady;
  if (!mount_ok) note_degraded("pan/tilt down: one view in the direction it points");
  const bool localizing = !sweep_records_ && sweep_.fast;
  double plan[kMaxViewDirections] = {};
  const std::size_t n = plan_sweep(localizing, plan);
  sweep_.planned = static_cast<std::uint8_t>(n);
  bool moving = false;  // the move to plan[k] is under way
  for (std::size_t k = 0; k < n; ++k) {
    if (mount_ok) {
      mount_ok = reach_direction(plan[k], moving);
      moving = false;
      if (!mount_ok && k > 0) break;
    } else if (k > 0) {
      break;
    }
    const double pan_rad = pt != nullptr ? pt->status().axes[0].position_rad : 0.0;
    const double tilt_rad = pt != nullptr ? pt->status().axes[1].position_rad : 0.0;
    Status s = capture_view(fc, pan_rad, tilt_rad);
    // The mount moves on while the view is computed (the localization's sweep), unless this view may
    // decide the answer (the last answer was localized): then the move waits for the decision, so that
    // a sweep cut short does not wait for a move it no longer needs.
    const bool move_on = localizing && mount_ok && k + 1 < n;
    const bool may_decide = sweep_.may_stop && sweep_.have_last && views_taken_ + 1u >= kSweepMinViews;
    if (move_on && !may_decide && (s == Status::kOk || s == Status::kCapacityExceeded)) {
      moving = start_move(plan[k + 1], board_->geometry().tilt_rad) == Status::kOk;
    }
    if (s == Status::kOk) s = extract_view(fc, pan_rad, tilt_rad);
    if (s != Status::kOk && s != Status::kCapacityExceeded) {
      ++counters_.views_failed;
      note_degraded("camera down: no camera features");
      break;
    }
    ++views_taken_;
    if (sweep_records_) {
      record_view(k, pan_rad, tilt_rad);
      if (!recorder_.recording()) break;  // the file failed: the rest of the sweep is not recorded
      continue;
    }
    take_view_features();
    if (k + 1 < n && sweep_decided()) break;
    if (move_on && may_decide) moving = start_move(plan[k + 1], board_->geometry().tilt_rad) == Status::kOk;
  }
  if (moving) wait_move_end();
}

bool LocalizationService::sweep_decided() {
  if (!sweep_.may_stop || views_taken_ < kSweepFirstCheckView || observation_.scan_mm.empty()) return false;
  // Recognition, coarse and fine pose, without the laser-alone fallbacks of the final answer: only a
  // recognized place can stop the sweep (and the laser's search over every node is the dearest part).
  // When it answers kOk, localize_with_fallback() answers the same.
  Outcome o;
  o.status = localizer_.localize(map_, observation_, config_.localizer,
                                 Span<algo::ParticleSnapshot>(final_samples_), &result_);
  o.ran_localizer = true;
  ++sweep_.answers;
  if (o.status == Status::kOk) o.answer = algo::classify_answer(o.status, result_, &o.reason);
  const bool localized = o.status == Status::kOk && o.answer == algo::PlaceAnswer::kLocalized &&
                         result_.converged && !result_.laser_only;
  if (!localized) {
    sweep_.have_last = false;
    return false;
  }
  const algo::Pose2 m = algo::compose(map_.node(result_.node).pose_in_map, result_.pose);
  const bool agree =
      sweep_.have_last && sweep_.last_node == result_.node &&
      std::hypot(m.x_mm - sweep_.last_map_pose.x_mm, m.y_mm - sweep_.last_map_pose.y_mm) <= kSweepAgreeMm &&
      std::fabs(algo::wrap_angle_rad(m.theta_rad - sweep_.last_map_pose.theta_rad)) <= kSweepAgreeRad;
  sweep_.have_last = true;
  sweep_.last_node = result_.node;
  sweep_.last_map_pose = m;
  if (!agree || views_taken_ < kSweepMinViews || !recognition_decisive()) return false;
  sweep_.decided = true;
  sweep_.outcome = o;
  return true;
}

bool LocalizationService::recognition_decisive() const {
  std::uint16_t own = 0, other = 0;
  bool candidate = false;
  for (const algo::CandidateReport& c : result_.candidates) {
    if (c.node == result_.node) {
      own = c.matched_points;
      candidate = c.candidate;
    } else if (c.matched_points > other) {
      other = c.matched_points;
    }
  }
  return candidate && own >= kSweepMinMatchedPoints && own >= other &&
         result_.confidence >= kSweepMinConfidence;
}

bool LocalizationService::begin_sweep(JsonWriter& out) {
  const char* sweep = request_.string("sweep");
  if (sweep != nullptr && std::strcmp(sweep, "fast") != 0 && std::strcmp(sweep, "full") != 0) {
    error(out, "bad localize", "\"sweep\" must be \"fast\" or \"full\"");
    return false;
  }
  sweep_ = SweepState();
  sweep_.fast = sweep == nullptr || std::strcmp(sweep, "fast") == 0;
  sweep_.may_stop = sweep_.fast && map_loaded_;
  return true;
}

}  // namespace hybridloc::firmware
