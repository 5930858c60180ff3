// optimize_pose_graph (pose_graph.h).
#include "pose_graph.h"

// clang-format off
#include "hybridloc/algo/eigen.h"  // first: the test builds' Eigen assertion hook
// clang-format on

#include <Eigen/Cholesky>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <limits>

namespace hybridloc::mapping::detail {
namespace {

// Keeps the normal equations regular when a pose has no link (its step is then zero).
constexpr double kDamping = 1e-9;
// Iterations stop when no pose moves more than this (mm, and rad for the heading).
constexpr double kConvergedMm = 1e-4;
constexpr double kConvergedRad = 1e-7;
constexpr int kMaxHalvings = 8;

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;

// The residual of a link (b's error in b's frame: x, y, heading; whitened by `w`, the square root
// of its information), and its Jacobians on a's and b's poses.
Vec3 residual(const PoseGraphLink& l, const Mat3& w, const algo::Pose2& xa, const algo::Pose2& xb, Mat3* ja,
              Mat3* jb) {
  const double ca = std::cos(xa.theta_rad), sa = std::sin(xa.theta_rad);
  const double cz = std::cos(l.b_in_a.theta_rad), sz = std::sin(l.b_in_a.theta_rad);
  const double dx = xb.x_mm - xa.x_mm, dy = xb.y_mm - xa.y_mm;
  // b in a's frame, then the difference to the measurement in the measurement's frame.
  const double px = ca * dx + sa * dy, py = -sa * dx + ca * dy;
  const double ex = px - l.b_in_a.x_mm, ey = py - l.b_in_a.y_mm;
  Vec3 e;
  e << cz * ex + sz * ey, -sz * ex + cz * ey,
      algo::wrap_angle_rad(xb.theta_rad - xa.theta_rad - l.b_in_a.theta_rad);
  if (ja == nullptr || jb == nullptr) return w * e;
  Eigen::Matrix2d rzt, rat, drat;
  rzt << cz, sz, -sz, cz;
  rat << ca, sa, -sa, ca;
  drat << -sa, ca, -ca, -sa;
  const Eigen::Vector2d d(dx, dy);
  ja->setZero();
  jb->setZero();
  ja->block<2, 2>(0, 0) = -rzt * rat;
  ja->block<2, 1>(0, 2) = rzt * drat * d;
  jb->block<2, 2>(0, 0) = rzt * rat;
  (*ja)(2, 2) = -1.0;
  (*jb)(2, 2) = 1.0;
  *ja = w * *ja;
  *jb = w * *jb;
  return w * e;
}

double huber_weight(double r, double k) {
  return r <= k ? 1.0 : k / r;
}
double huber_cost(double r, double k) {
  return r <= k ? r * r : 2.0 * k * r - k * k;
}

struct Problem {
  const std::vector<PoseGraphLink>& links;
  const std::vector<char>& active;
  std::size_t fixed;
  double huber;
  std::vector<std::ptrdiff_t> column;  // per pose: its first unknown, -1 for the fixed pose
  std::size_t unknowns = 0;
  std::vector<Mat3> whiten;  // per link: Lᵀ of its information L Lᵀ
  std::vector<char> valid;   // per link: its information is positive definite
};

void set_whitening(Problem* p) {
  p->whiten.assign(p->links.size(), Mat3::Zero());
  p->valid.assign(p->links.size(), 0);
  for (std::size_t li = 0; li < p->links.size(); ++li) {
    const Mat3 info =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p->links[li].information.data());
    if (!info.allFinite() ||
        (info - info.transpose()).cwiseAbs().maxCoeff() > 1e-9 * info.cwiseAbs().maxCoeff()) {
      continue;
    }
    const Eigen::LLT<Mat3> llt(info);
    if (llt.info() != Eigen::Success) continue;
    p->whiten[li] = llt.matrixU();
    p->valid[li] = 1;
  }
}

bool usable(const Problem& p, std::size_t li, std::size_t n) {
  return p.active[li] != 0 && p.valid[li] != 0 && p.links[li].a < n && p.links[li].b < n &&
         p.links[li].a != p.links[li].b;
}

double robust_cost(const Problem& p, const std::vector<algo::Pose2>& x) {
  double c = 0.0;
  for (std::size_t li = 0; li < p.links.size(); ++li) {
    if (!usable(p, li, x.size())) continue;
    const PoseGraphLink& l = p.links[li];
    c += huber_cost(residual(l, p.whiten[li], x[l.a], x[l.b], nullptr, nullptr).norm(), p.huber);
  }
  return c;
}

// One Gauss-Newton step (the weighted normal equations); false when the solve failed.
bool gauss_newton_step(const Problem& p, const std::vector<algo::Pose2>& x, Eigen::VectorXd* step) {
  std::vector<Eigen::Triplet<double>> h;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p.unknowns));
  for (std::size_t li = 0; li < p.links.size(); ++li) {
    if (!usable(p, li, x.size())) continue;
    const PoseGraphLink& l = p.links[li];
    Mat3 j[2];
    const Vec3 e = residual(l, p.whiten[li], x[l.a], x[l.b], &j[0], &j[1]);
    const double w = huber_weight(e.norm(), p.huber);
    const std::ptrdiff_t col[2] = {p.column[l.a], p.column[l.b]};
    for (int u = 0; u < 2; ++u) {
      if (col[u] < 0) continue;
      g.segment<3>(col[u]) += w * j[u].transpose() * e;
      for (int v = 0; v < 2; ++v) {
        if (col[v] < 0) continue;
        const Mat3 block = w * j[u].transpose() * j[v];
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) h.emplace_back(col[u] + r, col[v] + c, block(r, c));
        }
      }
    }
  }
  for (std::size_t k = 0; k < p.unknowns; ++k) h.emplace_back(k, k, kDamping);
  Eigen::SparseMatrix<double> hm(static_cast<Eigen::Index>(p.unknowns),
                                 static_cast<Eigen::Index>(p.unknowns));
  hm.setFromTriplets(h.begin(), h.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(hm);
  if (solver.info() != Eigen::Success) return false;
  *step = solver.solve(-g);
  return solver.info() == Eigen::Success && step->allFinite();
}

std::vector<algo::Pose2> moved(const Problem& p, const std::vector<algo::Pose2>& x,
                               const Eigen::VectorXd& step, double scale, double* largest_mm,
                               double* largest_rad) {
  std::vector<algo::Pose2> out = x;
  *largest_mm = 0.0;
  *largest_rad = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (p.column[k] < 0) continue;
    const Vec3 d = scale * step.segment<3>(p.column[k]);
    out[k].x_mm += d(0);
    out[k].y_mm += d(1);
    out[k].theta_rad = algo::wrap_angle_rad(out[k].theta_rad + d(2));
    *largest_mm = std::fmax(*largest_mm, std::hypot(d(0), d(1)));
    *largest_rad = std::fmax(*largest_rad, std::fabs(d(2)));
  }
  return out;
}

// Gauss-Newton with step halving until the robust cost stops falling.
std::size_t solve(const Problem& p, std::size_t max_iterations, std::vector<algo::Pose2>* x) {
  double cost = robust_cost(p, *x);
  std::size_t it = 0;
  for (; it < max_iterations; ++it) {
    Eigen::VectorXd step;
    if (!gauss_newton_step(p, *x, &step)) break;
    double scale = 1.0, mm = 0.0, rad = 0.0;
    bool better = false;
    for (int halving = 0; halving <= kMaxHalvings && !better; ++halving, scale *= 0.5) {
      std::vector<algo::Pose2> next = moved(p, *x, step, scale, &mm, &rad);
      const double c = robust_cost(p, next);
      if (c <= cost) {
        better = true;
        cost = c;
        *x = std::move(next);
      }
    }
    if (!better || (mm < kConvergedMm && rad < kConvergedRad)) break;
  }
  return it + 1;
}

}  // namespace

std::vector<algo::Pose2> optimize_pose_graph(const std::vector<algo::Pose2>& initial,
                                             const std::vector<PoseGraphLink>& links, std::size_t fixed,
                                             const PoseGraphOptions& options, PoseGraphStats* stats,
                                             std::vector<char>* dropped_links) {
  std::vector<algo::Pose2> x = initial;
  std::vector<char> active(links.size(), 1);
  Problem p{links, active, fixed, options.huber_sigma, std::vector<std::ptrdiff_t>(x.size(), -1), 0, {}, {}};
  set_whitening(&p);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (k == fixed) continue;
    p.column[k] = static_cast<std::ptrdiff_t>(p.unknowns);
    p.unknowns += 3;
  }
  PoseGraphStats s;
  Problem plain = p;  // cost without the robust kernel, for the stats
  plain.huber = std::numeric_limits<double>::infinity();
  s.cost_before = robust_cost(plain, x);
  if (p.unknowns > 0) {
    for (std::size_t round = 0; round < options.max_rounds; ++round) {
      ++s.rounds;
      s.iterations += solve(p, options.max_iterations, &x);
      if (round + 1 == options.max_rounds) break;  // what is dropped is solved without
      std::size_t dropped = 0;
      for (std::size_t li = 0; li < links.size(); ++li) {
        if (!links[li].may_drop || !usable(p, li, x.size())) continue;
        const PoseGraphLink& l = links[li];
        if (residual(l, p.whiten[li], x[l.a], x[l.b], nullptr, nullptr).norm() > options.reject_sigma) {
          active[li] = 0;
          ++dropped;
        }
      }
      s.dropped += dropped;
      if (dropped == 0) break;
    }
  }
  s.cost_after = robust_cost(plain, x);
  if (stats != nullptr) *stats = s;
  if (dropped_links != nullptr) {
    dropped_links->assign(links.size(), 0);
    for (std::size_t li = 0; li < links.size(); ++li) (*dropped_links)[li] = active[li] == 0 ? 1 : 0;
  }
  return x;
}

}  // namespace hybridloc::mapping::detail
