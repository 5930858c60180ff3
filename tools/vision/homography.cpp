// Homography fit and RANSAC (homography.h): our own normalized DLT on Eigen, a SplitMix64 sampler.
#include "homography.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace hybridloc::vision {
namespace {

std::uint64_t splitmix(std::uint64_t* s) {
  std::uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Similarity moving the points' centroid to 0 and their mean distance to sqrt(2).
Eigen::Matrix3d normalizer(const std::vector<Point2d>& p, const std::vector<int>& use) {
  double cx = 0.0, cy = 0.0;
  for (int i : use) {
    cx += p[static_cast<std::size_t>(i)].x;
    cy += p[static_cast<std::size_t>(i)].y;
  }
  cx /= static_cast<double>(use.size());
  cy /= static_cast<double>(use.size());
  double mean = 0.0;
  for (int i : use)
    mean += std::hypot(p[static_cast<std::size_t>(i)].x - cx, p[static_cast<std::size_t>(i)].y - cy);
  mean /= static_cast<double>(use.size());
  const double s = mean > 1e-12 ? std::sqrt(2.0) / mean : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1;
  return t;
}

bool collinear(const Point2d& a, const Point2d& b, const Point2d& c) {
  const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  const double scale = std::hypot(b.x - a.x, b.y - a.y) * std::hypot(c.x - a.x, c.y - a.y);
  return std::fabs(cross) <= 1e-3 * scale + 1e-9;
}

bool degenerate_sample(const std::vector<Point2d>& p, const int* idx) {
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      for (int c = b + 1; c < 4; ++c) {
        if (collinear(p[static_cast<std::size_t>(idx[a])], p[static_cast<std::size_t>(idx[b])],
                      p[static_cast<std::size_t>(idx[c])])) {
          return true;
        }
      }
    }
  }
  return false;
}

int count_inliers(const Matrix3& h, const std::vector<Point2d>& src, const std::vector<Point2d>& dst,
                  double thr, std::vector<bool>* inlier) {
  int n = 0;
  if (inlier != nullptr) inlier->assign(src.size(), false);
  for (std::size_t i = 0; i < src.size(); ++i) {
    Point2d q;
    if (!apply_homography(h, src[i], &q)) continue;
    if (std::hypot(q.x - dst[i].x, q.y - dst[i].y) <= thr) {
      ++n;
      if (inlier != nullptr) (*inlier)[i] = true;
    }
  }
  return n;
}

}  // namespace

bool apply_homography(const Matrix3& h, const Point2d& p, Point2d* out) {
  const double w = h[6] * p.x + h[7] * p.y + h[8];
  if (!(std::fabs(w) > 1e-12)) return false;
  out->x = (h[0] * p.x + h[1] * p.y + h[2]) / w;
  out->y = (h[3] * p.x + h[4] * p.y + h[5]) / w;
  return std::isfinite(out->x) && std::isfinite(out->y);
}

bool fit_homography(const std::vector<Point2d>& src, const std::vector<Point2d>& dst,
                    const std::vector<int>& use, Matrix3* h) {
  if (use.size() < 4 || src.size() != dst.size()) return false;
  const Eigen::Matrix3d ts = normalizer(src, use), td = normalizer(dst, use);
  Eigen::MatrixXd a(2 * use.size(), 9);
  for (std::size_t k = 0; k < use.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(use[k]);
    const Eigen::Vector3d s = ts * Eigen::Vector3d(src[i].x, src[i].y, 1.0);
    const Eigen::Vector3d d = td * Eigen::Vector3d(dst[i].x, dst[i].y, 1.0);
    const double x = s.x() / s.z(), y = s.y() / s.z(), u = d.x() / d.z(), v = d.y() / d.z();
    a.row(static_cast<Eigen::Index>(2 * k)) << -x, -y, -1, 0, 0, 0, u * x, u * y, u;
    a.row(static_cast<Eigen::Index>(2 * k + 1)) << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
  }
  // The null vector of A: the eigenvector of A^T A with the smallest eigenvalue.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(a.transpose() * a);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 9, 1> v = eig.eigenvectors().col(0);
  Eigen::Matrix3d hn;
  hn << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8);
  Eigen::Matrix3d hd = td.inverse() * hn * ts;
  if (!hd.allFinite() || std::fabs(hd.determinant()) < 1e-12 * std::pow(hd.norm(), 3)) return false;
  if (std::fabs(hd(2, 2)) > 1e-12) {
    hd /= hd(2, 2);
  } else {
    hd /= hd.norm();
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*h)[static_cast<std::size_t>(3 * r + c)] = hd(r, c);
  }
  return true;
}

RansacResult ransac_homography(const std::vector<Point2d>& src, const std::vector<Point2d>& dst,
                               const RansacParams& params) {
  RansacResult best;
  const int n = static_cast<int>(std::min(src.size(), dst.size()));
  best.inlier.assign(static_cast<std::size_t>(n), false);
  if (n < 4) return best;
  std::uint64_t state = params.seed;
  int needed = params.max_iterations;
  for (int it = 0; it < needed && it < params.max_iterations; ++it) {
    best.iterations = it + 1;
    int idx[4];
    for (int k = 0; k < 4; ++k) {
      bool again = true;
      while (again) {
        idx[k] = static_cast<int>(splitmix(&state) % static_cast<std::uint64_t>(n));
        again = false;
        for (int j = 0; j < k; ++j) again = again || idx[j] == idx[k];
      }
    }
    if (degenerate_sample(src, idx) || degenerate_sample(dst, idx)) continue;
    Matrix3 h;
    if (!fit_homography(src, dst, std::vector<int>(idx, idx + 4), &h)) continue;
    const int c = count_inliers(h, src, dst, params.threshold_px, nullptr);
    if (c > best.inliers) {
      best.inliers = c;
      best.h = h;
      best.found = c >= 4;
      // Iterations for `confidence` of one all-inlier sample at this inlier ratio.
      const double w = static_cast<double>(c) / n;
      const double p_good = std::pow(w, 4);
      if (p_good >= 1.0 - 1e-12) {
        needed = it + 1;
      } else if (p_good > 0.0) {
        const double k = std::log(1.0 - params.confidence) / std::log(1.0 - p_good);
        needed = static_cast<int>(std::min<double>(params.max_iterations, std::ceil(k)));
      }
    }
  }
  if (!best.found) return best;
  // Refit on the consensus while it grows.
  count_inliers(best.h, src, dst, params.threshold_px, &best.inlier);
  for (int round = 0; round < 5; ++round) {
    std::vector<int> use;
    for (int i = 0; i < n; ++i) {
      if (best.inlier[static_cast<std::size_t>(i)]) use.push_back(i);
    }
    Matrix3 h;
    if (!fit_homography(src, dst, use, &h)) break;
    std::vector<bool> in;
    const int c = count_inliers(h, src, dst, params.threshold_px, &in);
    if (c < best.inliers) break;
    const bool grew = c > best.inliers;
    best.h = h;
    best.inliers = c;
    best.inlier = in;
    if (!grew) break;
  }
  return best;
}

}  // namespace hybridloc::vision
