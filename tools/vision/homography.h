// Planar homographies for the vision tool (vision.cpp `find` and `match --homography`): apply,
// normalized DLT fit, and RANSAC over point correspondences. Host code (Eigen dynamic types and
// std::vector are fine here).
#pragma once

#include <cstdint>
#include <vector>

#include "opencv_xml.h"

namespace hybridloc::vision {

struct Point2d {
  double x = 0.0;
  double y = 0.0;
};

// H p (homogeneous, divided out). False when the point maps to infinity.
bool apply_homography(const Matrix3& h, const Point2d& p, Point2d* out);

// Least-squares DLT of dst ~ H src over the listed correspondences (>= 4), with Hartley's
// normalization; H scaled so that h33 = 1 (or unit norm when h33 ~ 0). False when degenerate.
bool fit_homography(const std::vector<Point2d>& src, const std::vector<Point2d>& dst,
                    const std::vector<int>& use, Matrix3* h);

struct RansacParams {
  double threshold_px = 3.0;  // reprojection distance in dst for an inlier
  int max_iterations = 10000;
  double confidence = 0.999;  // stop when an all-inlier sample was drawn with this probability
  std::uint64_t seed = 1;
};

struct RansacResult {
  bool found = false;
  Matrix3 h{};
  std::vector<bool> inlier;  // per correspondence
  int inliers = 0;
  int iterations = 0;
};

// RANSAC: minimal 4-point samples (collinear triples skipped), best consensus, then refits on the
// inliers until their count stops growing. found = false with fewer than 4 correspondences or no
// model with 4 inliers.
RansacResult ransac_homography(const std::vector<Point2d>& src, const std::vector<Point2d>& dst,
                               const RansacParams& params);

}  // namespace hybridloc::vision
