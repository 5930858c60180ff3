// Experiment 5 (experiment5.h): random walks with drifting odometry, tracking, kidnappings, lost and
// relocalization.
#include "hybridloc/sim/experiment5.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/tracker.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/stats.h"

namespace hybridloc::sim {

using algo::Pose2;

namespace {

double world_error_mm(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}
double world_error_deg(const Pose2& a, const Pose2& b) {
  return std::fabs(algo::rad_to_deg(algo::wrap_angle_rad(a.theta_rad - b.theta_rad)));
}
bool wrong(const Pose2& est, const Pose2& truth) {
  return world_error_mm(est, truth) > kWrongPlaceMm || world_error_deg(est, truth) > kWrongPlaceDeg;
}

bool segment_free(const Simulator& sim, const Vec2& a, const Vec2& b, double clearance_mm) {
  const double len = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
  const int n = static_cast<int>(std::ceil(len / 100.0));
  for (int k = 0; k <= n; ++k) {
    const double f = n > 0 ? static_cast<double>(k) / n : 0.0;
    if (!sim.is_free(Vec2{a.x_mm + f * (b.x_mm - a.x_mm), a.y_mm + f * (b.y_mm - a.y_mm)}, clearance_mm))
      return false;
  }
  return true;
}

// One run of the walks: the robot's truth and odometry, the tracker, the counts.
struct Walk {
  const Simulator& sim;
  const algo::Map& map;
  algo::Localizer& localizer;
  algo::Observation& obs;
  const algo::LocalizerConfig& config;
  const ObserveFn& observe;
  const Experiment5Options& o;
  Experiment5Result& res;
  algo::Rng rng;
  Walk(const Simulator& s, const algo::Map& m, algo::Localizer& l, algo::Observation& ob,
       const algo::LocalizerConfig& c, const ObserveFn& f, const Experiment5Options& opt,
       Experiment5Result& r, std::uint64_t seed)
      : sim(s), map(m), localizer(l), obs(ob), config(c), observe(f), o(opt), res(r), rng(seed) {}
  std::unique_ptr<algo::Tracker> tracker = std::make_unique<algo::Tracker>();
  std::unique_ptr<algo::LocalizationResult> answer = std::make_unique<algo::LocalizationResult>();
  std::vector<double> err_mm, err_deg, track_ms;
  Pose2 truth;
  double walked_mm = 0.0;
  bool fresh = true;           // the next global localization is a walk's first
  bool after_lost = false;     // the next global localization follows a `lost` after a kidnapping
  int since_kidnap = -1;       // scans since the last kidnapping (-1: none pending)
  bool started_wrong = false;  // the tracker started from a global localization at a wrong place
  bool undetected = false;     // a kidnapping not `lost` within 5 scans (its window closed)

  // The odometry step of the true step a -> b (the mapper walk's noise model).
  Pose2 odometry_step(const Pose2& a, const Pose2& b) {
    const MapperWalkOptions noise;
    const Pose2 step = algo::compose(algo::inverse(a), b);
    const double d = std::hypot(step.x_mm, step.y_mm);
    const double s_xy = d * noise.odometry_trans_per_mm + 2.0;
    const double s_th = noise.odometry_rot_rad + d * noise.odometry_rot_per_mm +
                        std::fabs(step.theta_rad) * noise.odometry_rot_per_rad;
    return Pose2{step.x_mm + rng.normal(0.0, s_xy), step.y_mm + rng.normal(0.0, s_xy),
                 algo::wrap_angle_rad(step.theta_rad + rng.normal(0.0, s_th))};
  }

  Pose2 node_to_world(std::uint16_t node, const Pose2& p) const {
    return algo::compose(sim.world().nodes[node].pose, p);
  }

  // A global localization at the truth; on `localized`, the tracker starts from it.
  void global() {
    algo::Rng r(rng.next_u64());
    (void)observe(truth, r, &obs);
    Span<algo::ParticleSnapshot> none;
    const Status s = localizer.localize_with_fallback(map, obs, config, none, answer.get(), nullptr);
    const char* reason = "";
    const bool localized = algo::classify_answer(s, *answer, &reason) == algo::PlaceAnswer::kLocalized;
    const bool right = localized && !wrong(node_to_world(answer->node, answer->pose), truth);
    if (localized && !right) ++res.global_wrong;
    started_wrong = localized && !right;
    if (fresh) {
      ++res.fresh_globals;
      res.fresh_right += right ? 1 : 0;
      fresh = false;
    }
    if (after_lost) {
      ++res.relocalization_tries;
      res.relocalized += right ? 1 : 0;
      after_lost = false;
    }
    if (localized) (void)tracker->start(map, answer->node, answer->pose);
  }

  // One step to `next` (the truth moves, the odometry with it unless carried), a scan, an update.
  void step(const Pose2& next, bool carried) {
    const Pose2 motion = carried ? Pose2{} : odometry_step(truth, next);
    if (!carried) walked_mm += std::hypot(next.x_mm - truth.x_mm, next.y_mm - truth.y_mm);
    truth = next;
    if (tracker->status() != algo::TrackStatus::kTracking) {
      global();
      return;
    }
    const std::vector<algo::Point2> scan = sim.scan(truth, rng);
    algo::TrackResult r;
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = tracker->update(map, motion, Span<const algo::Point2>(scan.data(), scan.size()), &r);
    track_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (s != Status::kOk) return;
    ++res.scans;
    count(r);
  }

  void count(const algo::TrackResult& r) {
    if (since_kidnap >= 0) ++since_kidnap;
    if (r.status == algo::TrackStatus::kLost) {
      if (since_kidnap >= 0 && since_kidnap <= 5) {
        ++res.lost_within_5;
        if (since_kidnap > res.lost_scans_max) res.lost_scans_max = since_kidnap;
        after_lost = true;
      } else if (started_wrong) {
        ++res.wrong_start_lost;  // the tracker caught a global localization's wrong place
      } else if (undetected) {
        ++res.lost_late;
        after_lost = true;
      } else {
        ++res.false_lost;
      }
      since_kidnap = -1;
      undetected = false;
      return;
    }
    if (since_kidnap >= 0 && since_kidnap <= 5) return;  // the kidnapping's window: not yet measured
    if (since_kidnap > 5) undetected = true;
    since_kidnap = -1;
    const Pose2 est = node_to_world(r.node, r.pose);
    ++res.tracked_scans;
    res.wrong_scans += wrong(est, truth) ? 1 : 0;
    res.wrong_scans_after_wrong_start += wrong(est, truth) && started_wrong ? 1 : 0;
    err_mm.push_back(world_error_mm(est, truth));
    err_deg.push_back(world_error_deg(est, truth));
  }

  // A free place inside a node region, at least min_mm from `from` (0: any), reached straight from
  // `from` within segment_max_mm when `straight`.
  bool pick(const Pose2& from, bool straight, double min_mm, Pose2* out) {
    for (int attempt = 0; attempt < 400; ++attempt) {
      Pose2 p;
      if (!random_free_pose(sim, rng, &p, nullptr, o.clearance_mm)) return false;
      const double d = world_error_mm(p, from);
      if (d < min_mm) continue;
      if (straight && (d > o.segment_max_mm || d < 300.0 ||
                       !segment_free(sim, Vec2{from.x_mm, from.y_mm}, Vec2{p.x_mm, p.y_mm}, o.clearance_mm)))
        continue;
      *out = p;
      return true;
    }
    return false;
  }

  void kidnap() {
    Pose2 to;
    if (!pick(truth, false, o.kidnap_min_mm, &to)) return;
    ++res.kidnaps;
    since_kidnap = 0;
    undetected = false;
    step(to, true);
  }

  // Turns on the spot toward `to`, then drives there; kidnaps at random moments on the way.
  void leg(const Pose2& to) {
    const double heading = std::atan2(to.y_mm - truth.y_mm, to.x_mm - truth.x_mm);
    const double turn = algo::wrap_angle_rad(heading - truth.theta_rad);
    const int turns = static_cast<int>(std::ceil(std::fabs(turn) / o.turn_step_rad));
    const double start_theta = truth.theta_rad;
    for (int k = 1; k <= turns; ++k) {
      step(Pose2{truth.x_mm, truth.y_mm, algo::wrap_angle_rad(start_theta + turn * k / turns)}, false);
    }
    const Pose2 from = truth;
    const double len = world_error_mm(from, to);
    const int n = static_cast<int>(std::ceil(len / o.step_mm));
    for (int k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      step(Pose2{from.x_mm + f * (to.x_mm - from.x_mm), from.y_mm + f * (to.y_mm - from.y_mm), heading},
           false);
      const bool window_open = since_kidnap >= 0;
      if (!window_open && tracker->status() == algo::TrackStatus::kTracking &&
          rng.uniform() < o.step_mm / o.kidnap_every_mm) {
        kidnap();
        return;  // a new leg from where it was carried
      }
    }
  }

  void run_one() {
    Pose2 start;
    if (!random_free_pose(sim, rng, &start, nullptr, o.clearance_mm)) return;
    truth = start;
    tracker->reset();
    fresh = true;
    after_lost = false;
    since_kidnap = -1;
    undetected = false;
    global();
    walked_mm = 0.0;
    int stuck = 0;
    // A kidnapping near the end is followed until it is lost (or its 5 scans pass) and relocalized.
    while ((walked_mm < o.walk_mm || since_kidnap >= 0 || after_lost) && stuck < 50) {
      Pose2 to;
      if (!pick(truth, true, 0.0, &to)) {
        ++stuck;
        continue;
      }
      leg(to);
    }
    res.walked_mm += walked_mm;
    ++res.walks;
  }
};

}  // namespace

Experiment5Result run_experiment5(const Simulator& sim, const algo::Map& map, algo::Localizer& localizer,
                                  algo::Observation& obs, const algo::LocalizerConfig& config,
                                  const ObserveFn& observe, const Experiment5Options& options) {
  Experiment5Result res;
  Walk w(sim, map, localizer, obs, config, observe, options, res, options.seed * 2654435761u + 55u);
  // Fresh global localizations at random free places of the same (static) scene, to compare the
  // relocalizations after `lost` with.
  for (int i = 0; i < options.fresh_trials; ++i) {
    if (!random_free_pose(sim, w.rng, &w.truth, nullptr, options.clearance_mm)) break;
    w.fresh = true;
    w.global();
  }
  for (int i = 0; i < options.walks; ++i) w.run_one();
  res.p95_error_mm = percentile(w.err_mm, 0.95);
  res.p95_error_deg = percentile(w.err_deg, 0.95);
  res.median_error_mm = percentile(w.err_mm, 0.5);
  res.median_error_deg = percentile(w.err_deg, 0.5);
  res.max_error_mm = percentile(w.err_mm, 1.0);
  res.track_ms_median = percentile(w.track_ms, 0.5);
  return res;
}

namespace {

// A figure, or null when nothing was measured for it (docs/bad-input.md: no statistic over nothing).
std::string figure(bool measured, double value, int decimals) {
  if (!measured) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace

std::string experiment5_json(const Experiment5Result& r) {
  const bool tracked = r.tracked_scans > 0;
  char counts[512];
  std::snprintf(
      counts, sizeof counts,
      "\"walks\": %d, \"walked_m\": %.1f, \"scans\": %d, \"tracked_scans\": %d, \"kidnaps\": %d, "
      "\"lost_scans_max\": %d, \"lost_late\": %d, \"false_lost\": %d, \"relocalization_tries\": %d, "
      "\"global_wrong_place\": %d, \"wrong_start_lost\": %d, \"wrong_scans_after_wrong_start\": %d",
      r.walks, r.walked_mm / 1000.0, r.scans, r.tracked_scans, r.kidnaps, r.lost_scans_max, r.lost_late,
      r.false_lost, r.relocalization_tries, r.global_wrong, r.wrong_start_lost,
      r.wrong_scans_after_wrong_start);
  return "{\"p95_error_mm\": " + figure(tracked, r.p95_error_mm, 2) +
         ", \"p95_error_deg\": " + figure(tracked, r.p95_error_deg, 3) +
         ", \"wrong_place_rate\": " + figure(tracked, r.wrong_place_rate(), 4) +
         ", \"lost_within_5_scans_rate\": " + figure(r.kidnaps > 0, r.lost_within_5_rate(), 4) +
         ", \"relocalized_rate\": " + figure(r.relocalization_tries > 0, r.relocalized_rate(), 4) +
         ", \"fresh_localized_right_rate\": " + figure(r.fresh_globals > 0, r.fresh_rate(), 4) +
         ", \"median_error_mm\": " + figure(tracked, r.median_error_mm, 2) +
         ", \"median_error_deg\": " + figure(tracked, r.median_error_deg, 3) +
         ", \"max_error_mm\": " + figure(tracked, r.max_error_mm, 1) + ", " + counts + "}";
}

std::string experiment5_summary(const Experiment5Result& r) {
  if (r.tracked_scans == 0) {
    return "experiment 5 (tracking): nothing tracked (" + std::to_string(r.walks) + " walks, " +
           std::to_string(r.fresh_globals) + " global localizations, none localized and right to start from)";
  }
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "experiment 5 (tracking): %d walks, %.1f m, %d scans; p95 error %.1f mm, %.2f deg; wrong place "
      "%.2f %%; kidnaps %d, lost within 5 scans %.1f %% (at most %d scans), relocalized %.1f %% of %d "
      "(fresh %.1f %% of %d); false lost %d; global wrong places %d (%d caught lost); %.2f ms an update",
      r.walks, r.walked_mm / 1000.0, r.scans, r.p95_error_mm, r.p95_error_deg, 100.0 * r.wrong_place_rate(),
      r.kidnaps, 100.0 * r.lost_within_5_rate(), r.lost_scans_max, 100.0 * r.relocalized_rate(),
      r.relocalization_tries, 100.0 * r.fresh_rate(), r.fresh_globals, r.false_lost, r.global_wrong,
      r.wrong_start_lost, r.track_ms_median);
  return buf;
}

}  // namespace hybridloc::sim
