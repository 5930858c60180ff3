// Least-squares rigid transform by SVD of the cross-covariance (Arun, Huang &
// Blostein 1987), with the reflection fix of Umeyama 1991, and the Z-Y-X angles
// of the rotation. See docs/recognition.md.
#include "hybridloc/algo/rigid_fit.h"

#include <cmath>

namespace hybridloc::algo {

namespace {

// A point set whose second singular value (of the centred points) is below this
// fraction of the first is collinear.
constexpr double kCollinearRatio = 1e-3;
// A point set whose RMS spread is below this fraction of its coordinate
// magnitude (plus 1 mm) is coincident: float coordinates cannot resolve it.
constexpr double kCoincidentRatio = 1e-5;

// 3x3 determinant by cofactors (Eigen's determinant() needs <Eigen/LU>, which
// algo/eigen.h does not include).
double det3(const Eigen::Matrix3d& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
         m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

Eigen::Vector3d to_vector(const Point3& p) {
  return Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm);
}

Eigen::Vector3d centroid_of(Span<const Point3> points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Point3& p : points) sum += to_vector(p);
  return sum / static_cast<double>(points.size());
}

// Collinear or coincident, judged from the singular values of the centred points
// (the square roots of the eigenvalues of their scatter matrix).
bool degenerate(Span<const Point3> points, const Eigen::Vector3d& centroid) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double max_abs_mm = 0.0;
  for (const Point3& p : points) {
    const Eigen::Vector3d d = to_vector(p) - centroid;
    scatter.noalias() += d * d.transpose();
    max_abs_mm = std::fmax(max_abs_mm, to_vector(p).cwiseAbs().maxCoeff());
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter);  // singular values only
  const Eigen::Vector3d& lambda = svd.singularValues();  // descending, >= 0
  const double rms_spread_mm = std::sqrt(lambda(0) / static_cast<double>(points.size()));
  if (rms_spread_mm <= kCoincidentRatio * (max_abs_mm + 1.0)) return true;
  return std::sqrt(lambda(1)) <= kCollinearRatio * std::sqrt(lambda(0));
}

}  // namespace

Result<RigidTransform> fit_rigid(Span<const Point3> from_mm, Span<const Point3> to_mm) {
  if (from_mm.size() != to_mm.size()) return Status::kInvalidArgument;
  if (from_mm.size() < 3) return Status::kTooFewPoints;
  for (std::size_t i = 0; i < from_mm.size(); ++i) {
    if (!is_finite(from_mm[i]) || !is_finite(to_mm[i])) return Status::kNonFiniteInput;
  }
  const Eigen::Vector3d c_from = centroid_of(from_mm);
  const Eigen::Vector3d c_to = centroid_of(to_mm);
  if (degenerate(from_mm, c_from) || degenerate(to_mm, c_to)) return Status::kDegenerateGeometry;

  // H = sum (p - c_p)(v - c_v)^T = U S V^T; R = V diag(1, 1, d) U^T with
  // d = sign(det(V U^T)) so that R is a rotation, never a reflection.
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from_mm.size(); ++i) {
    h.noalias() += (to_vector(from_mm[i]) - c_from) * (to_vector(to_mm[i]) - c_to).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Vector3d signs(1.0, 1.0, det3(v * u.transpose()) < 0.0 ? -1.0 : 1.0);

  RigidTransform out;
  out.rotation = v * signs.asDiagonal() * u.transpose();
  out.translation_mm = c_to - out.rotation * c_from;
  return out;
}

Pose6 pose6_from_transform(const RigidTransform& t) {
  // R = Rz(yaw) Ry(pitch) Rx(roll); r_ij 1-based in the comments, 0-based in code.
  const Eigen::Matrix3d& r = t.rotation;
  Pose6 p;
  p.x_mm = t.translation_mm(0);
  p.y_mm = t.translation_mm(1);
  p.z_mm = t.translation_mm(2);
  p.yaw_rad = std::atan2(r(1, 0), r(0, 0));                          // atan2(r21, r11)
  p.pitch_rad = std::atan2(-r(2, 0), std::hypot(r(2, 1), r(2, 2)));  // atan2(-r31, hypot(r32, r33))
  p.roll_rad = std::atan2(r(2, 1), r(2, 2));                         // atan2(r32, r33)
  return p;
}

RigidTransform transform_from_pose6(const Pose6& p) {
  const double cz = std::cos(p.yaw_rad), sz = std::sin(p.yaw_rad);
  const double cy = std::cos(p.pitch_rad), sy = std::sin(p.pitch_rad);
  const double cx = std::cos(p.roll_rad), sx = std::sin(p.roll_rad);
  Eigen::Matrix3d rz, ry, rx;
  rz << cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0;
  ry << cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy;
  rx << 1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx;
  RigidTransform t;
  t.rotation = rz * ry * rx;
  t.translation_mm = Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm);
  return t;
}

}  // namespace hybridloc::algo
