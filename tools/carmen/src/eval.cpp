#include "hybridloc/carmen/eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "hybridloc/algo/rng.h"

namespace hybridloc::carmen {

namespace {

// CPU time of the calling thread and wall time, in ms.
struct Clock {
  double cpu_ms = 0.0;
  double wall_ms = 0.0;
  static Clock now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    const auto wall = std::chrono::steady_clock::now().time_since_epoch();
    return Clock{1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec),
                 std::chrono::duration<double, std::milli>(wall).count()};
  }
};

}  // namespace

std::vector<PairCase> make_cases(const Log& log, const MatchResult& match, const Sigma& sigma,
                                 std::uint64_t seed, std::size_t max_pairs, const PointOptions& points) {
  const std::size_t n = max_pairs == 0 ? match.pairs.size() : std::min(max_pairs, match.pairs.size());
  algo::Rng rng(seed);
  std::vector<PairCase> cases;
  cases.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    PairCase c;
    c.pair = match.pairs[i];
    scan_points_mm(log.scans[c.pair.reference_scan], points, &c.reference_mm);
    scan_points_mm(log.scans[c.pair.query_scan], points, &c.query_mm);
    const double dx = rng.normal(0.0, sigma.x_mm);
    const double dy = rng.normal(0.0, sigma.y_mm);
    const double dt = rng.normal(0.0, algo::deg_to_rad(sigma.theta_deg));
    c.guess = algo::Pose2{c.pair.truth.x_mm + dx, c.pair.truth.y_mm + dy,
                          algo::wrap_angle_rad(c.pair.truth.theta_rad + dt)};
    cases.push_back(std::move(c));
  }
  return cases;
}

double translation_error_mm(const algo::Pose2& estimate, const algo::Pose2& truth) {
  return std::hypot(estimate.x_mm - truth.x_mm, estimate.y_mm - truth.y_mm);
}

double rotation_error_deg(const algo::Pose2& estimate, const algo::Pose2& truth) {
  return std::fabs(algo::rad_to_deg(algo::wrap_angle_rad(estimate.theta_rad - truth.theta_rad)));
}

Summary summarize(const std::vector<PairOutcome>& outcomes) {
  Summary s;
  s.pairs = outcomes.size();
  std::vector<double> t, r, ms, wall, setup;
  for (const PairOutcome& o : outcomes) {
    setup.push_back(o.setup_ms);
    if (!o.estimated) continue;
    ++s.estimated;
    if (o.success) ++s.successes;
    t.push_back(o.trans_err_mm);
    r.push_back(o.rot_err_deg);
    ms.push_back(o.ms);
    wall.push_back(o.wall_ms);
  }
  s.success_rate = s.pairs == 0 ? 0.0 : static_cast<double>(s.successes) / static_cast<double>(s.pairs);
  s.trans_mm = describe(t);
  s.rot_deg = describe(r);
  s.ms = describe(ms);
  s.wall_ms = describe(wall);
  s.setup_ms = describe(setup);
  return s;
}

std::vector<MethodRun> evaluate(const std::vector<PairCase>& cases, const std::vector<Aligner*>& aligners,
                                const PairCallback& on_pair) {
  std::vector<MethodRun> runs(aligners.size());
  for (std::size_t m = 0; m < aligners.size(); ++m) {
    runs[m].name = aligners[m]->name();
    runs[m].outcomes.resize(cases.size());
  }
  std::vector<const PairOutcome*> row(aligners.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const PairCase& c = cases[i];
    for (std::size_t m = 0; m < aligners.size(); ++m) {
      PairOutcome& o = runs[m].outcomes[i];
      std::string error;
      Clock t0 = Clock::now();
      const bool ready = aligners[m]->set_reference(c.reference_mm, &error);
      o.setup_ms = Clock::now().cpu_ms - t0.cpu_ms;
      if (ready) {
        algo::Pose2 estimate;
        t0 = Clock::now();
        const bool aligned = aligners[m]->align(c.query_mm, c.guess, &estimate, &error);
        const Clock t1 = Clock::now();
        o.ms = t1.cpu_ms - t0.cpu_ms;
        o.wall_ms = t1.wall_ms - t0.wall_ms;
        if (aligned && algo::is_finite(estimate)) {
          o.estimated = true;
          o.estimate = estimate;
          o.trans_err_mm = translation_error_mm(estimate, c.pair.truth);
          o.rot_err_deg = rotation_error_deg(estimate, c.pair.truth);
          o.success = o.trans_err_mm < kSuccessTranslationMm && o.rot_err_deg < kSuccessRotationDeg;
        } else if (aligned) {
          error = "non-finite estimate";
        }
      }
      if (!o.estimated) o.error = error.empty() ? "no estimate" : error;
      row[m] = &o;
    }
    if (on_pair) on_pair(i, row);
  }
  for (MethodRun& r : runs) r.summary = summarize(r.outcomes);
  return runs;
}

}  // namespace hybridloc::carmen
