// Evaluation of scan aligners on relation pairs of a CARMEN log (issue 3). Host code.
//
// For each pair, scan t1 is the reference (the node's spatial layout, its sensor frame
// is the node frame {N}) and scan t2 is the query (the robot's scan, {R}). Every method
// starts from the same guess: the true pose of {R} in {N} plus Gaussian noise, one
// (x, y, θ) draw of algo::Rng(seed) per pair in pair order. Errors: translation
// |t_est - t_true| in mm, rotation |wrap(θ_est - θ_true)| in degrees; a pair succeeds
// when both are below kSuccessTranslationMm and kSuccessRotationDeg.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/relations.h"
#include "hybridloc/carmen/scan_points.h"
#include "hybridloc/carmen/stats.h"

namespace hybridloc::carmen {

inline constexpr double kSuccessTranslationMm = 100.0;
inline constexpr double kSuccessRotationDeg = 2.0;

// Standard deviations of the noise added to the true pose to make the guess.
struct Sigma {
  double x_mm = 100.0;  // the paper's e_x, e_y, e_θ
  double y_mm = 100.0;
  double theta_deg = 5.0;
};

struct PairCase {
  ScanPair pair;
  std::vector<algo::Point2> reference_mm;  // scan t1 in its sensor frame {N}
  std::vector<algo::Point2> query_mm;      // scan t2 in its sensor frame {R}
  algo::Pose2 guess;                       // {R} in {N}: truth + noise
};

// The cases of the first `max_pairs` pairs of `match` (0: all of them).
std::vector<PairCase> make_cases(const Log& log, const MatchResult& match, const Sigma& sigma,
                                 std::uint64_t seed, std::size_t max_pairs, const PointOptions& points);

// A method under evaluation.
class Aligner {
 public:
  virtual ~Aligner() = default;
  virtual std::string name() const = 0;
  // One-time work on the reference scan of a pair (timed apart from align(), as "setup").
  virtual bool set_reference(const std::vector<algo::Point2>& reference_mm, std::string* error) = 0;
  // Pose of the query scan in the reference frame, starting from `guess`.
  virtual bool align(const std::vector<algo::Point2>& query_mm, const algo::Pose2& guess,
                     algo::Pose2* estimate, std::string* error) = 0;
};

struct PairOutcome {
  bool estimated = false;  // align() returned a pose
  std::string error;       // why not, when !estimated
  algo::Pose2 estimate;
  double trans_err_mm = 0.0;
  double rot_err_deg = 0.0;
  double ms = 0.0;        // CPU time of align() on its thread: the cost on one core, whatever the load
  double wall_ms = 0.0;   // wall time of align()
  double setup_ms = 0.0;  // CPU time of set_reference()
  bool success = false;
};

struct Summary {
  std::size_t pairs = 0;
  std::size_t estimated = 0;  // pairs with a pose; error statistics are over these
  std::size_t successes = 0;
  double success_rate = 0.0;  // successes / pairs
  Stats trans_mm;
  Stats rot_deg;
  Stats ms;       // CPU time of align()
  Stats wall_ms;  // wall time of align()
  Stats setup_ms;
};

struct MethodRun {
  std::string name;
  bool available = true;  // false: the method could not run (a peer built without its library)
  std::string unavailable_reason;
  std::vector<PairOutcome> outcomes;  // one per case
  Summary summary;
};

double translation_error_mm(const algo::Pose2& estimate, const algo::Pose2& truth);
double rotation_error_deg(const algo::Pose2& estimate, const algo::Pose2& truth);
Summary summarize(const std::vector<PairOutcome>& outcomes);

// Called after every pair with (pair index, outcomes of that pair, one per aligner).
using PairCallback = std::function<void(std::size_t, const std::vector<const PairOutcome*>&)>;

// Runs every aligner on every case: pair by pair, all aligners on a pair before the
// next pair (so that machine load affects them alike). Runs are in aligner order.
std::vector<MethodRun> evaluate(const std::vector<PairCase>& cases, const std::vector<Aligner*>& aligners,
                                const PairCallback& on_pair = nullptr);

}  // namespace hybridloc::carmen
