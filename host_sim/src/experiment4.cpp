// Experiment 4 (experiment4.h): localize, and while ambiguous drive the suggested motion and look again.
#include "hybridloc/sim/experiment4.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/stats.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

namespace {

double cpu_now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
}

// The odometry of a true motion, with the simulator's mapper drift (mapper_walk.h).
algo::Pose2 odometry_of(const algo::Pose2& m, algo::Rng& rng) {
  const MapperWalkOptions noise;
  const double d = std::hypot(m.x_mm, m.y_mm);
  const double s_xy = d * noise.odometry_trans_per_mm + 2.0;
  const double s_th = noise.odometry_rot_rad + d * noise.odometry_rot_per_mm +
                      std::fabs(m.theta_rad) * noise.odometry_rot_per_rad;
  return algo::Pose2{m.x_mm + rng.normal(0.0, s_xy), m.y_mm + rng.normal(0.0, s_xy),
                     algo::wrap_angle_rad(m.theta_rad + rng.normal(0.0, s_th))};
}

}  // namespace

Experiment4::Experiment4(const Simulator& world_sim, const algo::Map& map, algo::Localizer& localizer,
                         const algo::Observation& obs, Exp4Observe observe)
    : world_(world_sim), map_(map), localizer_(localizer), obs_(obs), observe_(std::move(observe)) {}

bool Experiment4::path_free(const algo::Pose2& from, const algo::Pose2& motion) const {
  const double d = std::hypot(motion.x_mm, motion.y_mm);
  const int steps = static_cast<int>(d / kExp4PathStepMm) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    const algo::Pose2 q = algo::compose(from, algo::Pose2{f * motion.x_mm, f * motion.y_mm, 0.0});
    if (!world_.is_free(Vec2{q.x_mm, q.y_mm}, kExp4PathClearanceMm)) return false;
  }
  return true;
}

Exp4Trial Experiment4::trial(const Simulator& scene, const algo::Pose2& start,
                             const algo::LocalizerConfig& config, std::uint64_t seed) {
  Exp4Trial t;
  t.start = start;
  algo::Pose2 truth = start;
  algo::Rng rng(seed * 2862933555777941757ull + 3037000493ull);
  const World& w = world_.world();
  const Span<algo::ParticleSnapshot> snaps(final_.get(), 1);
  double cpu0 = cpu_now_ms();
  Status s = localizer_.localize_with_fallback(map_, obs_, config, snaps, result_.get(), nullptr);
  const char* reason = "";
  algo::PlaceAnswer a = algo::classify_answer(s, *result_, &reason);
  bool kept = look_->keep(map_, *result_, a, final_.get(), false);
  t.robot_ms = kExp4SweepMs;
  for (int k = 0;; ++k) {
    t.answer[k] = a;
    bool right = false;
    if (s == Status::kOk && a == algo::PlaceAnswer::kLocalized && result_->node < w.nodes.size()) {
      const algo::Pose2 est = algo::compose(w.nodes[result_->node].pose, result_->pose);
      const double e_mm = std::hypot(est.x_mm - truth.x_mm, est.y_mm - truth.y_mm);
      const double e_deg = std::fabs(algo::rad_to_deg(algo::wrap_angle_rad(est.theta_rad - truth.theta_rad)));
      right = e_mm <= kWrongPlaceMm && e_deg <= kWrongPlaceDeg;
      t.wrong_place = !right;
    } else {
      t.wrong_place = false;
    }
    for (int j = k; j <= kExp4MaxMoves; ++j) t.right_after[j] = right;
    if (!kept) {
      t.stop = s != Status::kOk ? status_message(s) : algo::place_answer_name(a);
      break;
    }
    if (k == kExp4MaxMoves) {
      t.stop = "moves used up";
      break;
    }
    const algo::SuggestedMotion m =
        look_->suggest(map_, *result_, obs_.scan_mm.span(), algo::kLookDefaultFreeMm);
    if (m.verdict != algo::MotionVerdict::kSuggested && m.verdict != algo::MotionVerdict::kNewView) {
      t.stop = algo::motion_verdict_name(m.verdict);
      if (m.verdict == algo::MotionVerdict::kNoFreePath) {
        t.stop_detail = "motions blocked by the scan " + std::to_string(m.blocked_by_scan) + ", by a map " +
                        std::to_string(m.blocked_by_map);
      }
      break;
    }
    if (!path_free(truth, m.motion)) {
      t.stop = "suggested path blocked in the world";
      break;
    }
    t.cpu_ms += cpu_now_ms() - cpu0;
    truth = algo::compose(truth, m.motion);
    ++t.moves;
    t.robot_ms += 2.0 * std::fabs(algo::rad_to_deg(m.heading_rad)) / kExp4TurnDegPerS * 1000.0 +
                  m.distance_mm / kExp4DriveMmPerS * 1000.0 + kExp4SweepMs;
    (void)observe_(scene, truth, rng);
    const algo::Pose2 odometry = odometry_of(m.motion, rng);
    cpu0 = cpu_now_ms();
    algo::LookReport report;
    s = look_->look(map_, obs_, config, odometry, localizer_, snaps, result_.get(), &report);
    a = algo::classify_answer(s, *result_, &reason);
    kept = look_->keep(map_, *result_, a, final_.get(), true);
  }
  t.cpu_ms += cpu_now_ms() - cpu0;
  t.robot_ms += t.cpu_ms;
  t.final_truth = truth;
  t.reason = reason;
  if (s == Status::kOk && a != algo::PlaceAnswer::kNotLocalized && result_->node < w.nodes.size()) {
    t.final_node = result_->node;
    t.final_estimate = algo::compose(w.nodes[result_->node].pose, result_->pose);
  }
  return t;
}

Exp4Summary summarize_experiment4(const std::vector<Exp4Trial>& trials) {
  Exp4Summary s;
  s.trials = static_cast<int>(trials.size());
  if (trials.empty()) return s;
  std::vector<double> robot, cpu;
  double moves = 0.0, wrong = 0.0;
  for (const Exp4Trial& t : trials) {
    for (int k = 0; k <= kExp4MaxMoves; ++k)
      s.localized_right_rate_by_moves[k] += t.right_after[k] ? 1.0 : 0.0;
    moves += t.moves;
    wrong += t.wrong_place ? 1.0 : 0.0;
    robot.push_back(t.robot_ms);
    cpu.push_back(t.cpu_ms);
  }
  const double n = static_cast<double>(trials.size());
  for (double& r : s.localized_right_rate_by_moves) r /= n;
  s.wrong_place_rate = wrong / n;
  s.moves_mean = moves / n;
  s.robot_ms_median = percentile(robot, 0.5);
  s.cpu_ms_median = percentile(cpu, 0.5);
  std::map<std::string, int> stops;
  for (const Exp4Trial& t : trials) ++stops[t.stop];
  for (const auto& [why, count] : stops) s.stops.emplace_back(why, count);
  std::stable_sort(s.stops.begin(), s.stops.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return s;
}

std::string experiment4_csv(const std::vector<Exp4Trial>& trials) {
  std::ostringstream o;
  o << "start_x_mm,start_y_mm,start_theta_deg,moves,answer0,answer1,answer2,right0,right1,right2,wrong_place,"
       "stop,stop_detail,final_x_mm,final_y_mm,final_node,estimate_x_mm,estimate_y_mm,estimate_theta_deg,"
       "robot_ms,cpu_ms,"
       "reason\n";
  for (const Exp4Trial& t : trials) {
    o << t.start.x_mm << "," << t.start.y_mm << "," << algo::rad_to_deg(t.start.theta_rad) << "," << t.moves;
    for (int k = 0; k <= kExp4MaxMoves; ++k)
      o << "," << (k <= t.moves ? algo::place_answer_name(t.answer[k]) : "");
    for (int k = 0; k <= kExp4MaxMoves; ++k) o << "," << (t.right_after[k] ? 1 : 0);
    o << "," << (t.wrong_place ? 1 : 0) << "," << t.stop << "," << t.stop_detail << "," << t.final_truth.x_mm
      << "," << t.final_truth.y_mm << "," << t.final_node << "," << t.final_estimate.x_mm << ","
      << t.final_estimate.y_mm << "," << algo::rad_to_deg(t.final_estimate.theta_rad) << "," << t.robot_ms
      << "," << t.cpu_ms << ",\"" << t.reason << "\"\n";
  }
  return o.str();
}

std::string experiment4_markdown(const std::vector<Exp4Trial>& trials, const std::string& variant) {
  const Exp4Summary e4 = summarize_experiment4(trials);
  std::ostringstream md;
  md << std::fixed;
  md << "\n## Experiment 4: look again (at experiment 3's positions, " << variant
     << " variant)\n\nWhile the answer is ambiguous the robot drives the suggested motion (free path checked "
        "in "
        "the world) and continues, at most "
     << kExp4MaxMoves << " moves; " << e4.trials
     << " positions.\n\n| after moves | 0 | 1 | 2 |\n|---|---|---|---|\n| localized and right |";
  for (int k = 0; k <= kExp4MaxMoves; ++k)
    md << " " << std::setprecision(1) << 100.0 * e4.localized_right_rate_by_moves[k] << " % |";
  md << "\n\nWrong place " << std::setprecision(1) << 100.0 * e4.wrong_place_rate << " %, moves "
     << std::setprecision(2) << e4.moves_mean << " on average; robot time median " << std::setprecision(1)
     << e4.robot_ms_median / 1000.0 << " s (modelled: " << kExp4SweepMs / 1000.0 << " s a sweep, "
     << std::setprecision(0) << kExp4DriveMmPerS << " mm/s), CPU median " << std::setprecision(1)
     << e4.cpu_ms_median << " ms. Stopped:";
  for (std::size_t i = 0; i < e4.stops.size(); ++i)
    md << (i > 0 ? "," : "") << " " << e4.stops[i].second << " " << e4.stops[i].first;
  md << ".\n";
  return md.str();
}

std::string experiment4_line(const Exp4Summary& s) {
  std::ostringstream o;
  o << "experiment 4 (look again): localized and right " << 100.0 * s.localized_right_rate_by_moves[0]
    << " / " << 100.0 * s.localized_right_rate_by_moves[1] << " / "
    << 100.0 * s.localized_right_rate_by_moves[2] << " % after 0 / 1 / 2 moves, wrong place "
    << 100.0 * s.wrong_place_rate << " %, moves " << s.moves_mean << " on average";
  return o.str();
}

std::string json_experiment4(const Exp4Summary& s) {
  std::ostringstream o;
  o.precision(6);
  o << "{\"trials\": " << s.trials << ", \"localized_right_rate_by_moves\": [";
  for (int k = 0; k <= kExp4MaxMoves; ++k) o << (k > 0 ? ", " : "") << s.localized_right_rate_by_moves[k];
  o << "], \"wrong_place_rate\": " << s.wrong_place_rate << ", \"moves_mean\": " << s.moves_mean
    << ", \"robot_ms_median\": " << s.robot_ms_median << ", \"cpu_ms_median\": " << s.cpu_ms_median
    << ", \"robot_ms_model\": \"" << kExp4SweepMs << " ms a sweep, " << kExp4DriveMmPerS << " mm/s, "
    << kExp4TurnDegPerS << " deg/s, plus the CPU time\", \"stops\": {";
  for (std::size_t i = 0; i < s.stops.size(); ++i)
    o << (i > 0 ? ", " : "") << "\"" << s.stops[i].first << "\": " << s.stops[i].second;
  o << "}}";
  return o.str();
}

}  // namespace hybridloc::sim
