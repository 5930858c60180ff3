// A least-squares SE(2) pose graph: every pose from all relative measurements at once (Gauss-Newton
// on the sparse normal equations), one pose held fixed. A robust step keeps a wrong measurement from
// bending the graph: Huber weights while solving, then the links whose residual stays beyond
// PoseGraphOptions::reject_sigma are dropped (only links marked may_drop: the caller keeps the links that
// join the graph) and the graph is solved again. Without a loop the answer is the chained
// measurements exactly. Private to the mapping layer; used by scan_graph.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping::detail {

struct PoseGraphLink {
  std::size_t a = 0, b = 0;
  algo::Pose2 b_in_a;  // the measurement: pose b in pose a's frame
  // The measurement's information (inverse covariance), row-major, of the error of b's pose in b's
  // own frame: x, y (mm), heading (rad). Symmetric positive definite, else the link is ignored.
  std::array<double, 9> information{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  bool may_drop = true;  // false: never rejected (e.g. the walk's consecutive steps)

  // Independent errors: σ in x and y, σ of the heading.
  void set_sigmas(double sigma_mm, double sigma_rad) {
    information = {1.0 / (sigma_mm * sigma_mm),  0.0, 0.0, 0.0, 1.0 / (sigma_mm * sigma_mm), 0.0, 0.0, 0.0,
                   1.0 / (sigma_rad * sigma_rad)};
  }
};

struct PoseGraphOptions {
  std::size_t max_iterations = 30;
  double huber_sigma = 2.0;    // residuals (in σ) beyond this weigh linearly
  double reject_sigma = 5.0;   // after a solve, droppable links beyond this are dropped
  std::size_t max_rounds = 4;  // solves with links dropped in between
};

struct PoseGraphStats {
  std::size_t iterations = 0;  // Gauss-Newton steps over all rounds
  std::size_t rounds = 0;
  std::size_t dropped = 0;                     // links rejected by the robust step
  double cost_before = 0.0, cost_after = 0.0;  // Σ squared residuals (σ units), kept links, no weights
};

// Poses (all `initial.size()`) minimizing Σ ρ(|r_l|²) over the links; `fixed` keeps its initial pose.
// Links with an index out of range are ignored. *dropped_links (optional): 1 for each link rejected.
std::vector<algo::Pose2> optimize_pose_graph(const std::vector<algo::Pose2>& initial,
                                             const std::vector<PoseGraphLink>& links, std::size_t fixed,
                                             const PoseGraphOptions& options, PoseGraphStats* stats = nullptr,
                                             std::vector<char>* dropped_links = nullptr);

}  // namespace hybridloc::mapping::detail
