// Stage 2, coarse pose: least-squares rigid transform between matched 3D points
// by SVD (Arun et al. 1987; paper eq. 3-5), and its Z-Y-X angles.
#pragma once

#include "hybridloc/algo/eigen.h"

#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"

namespace hybridloc::algo {

// Maps points of the robot frame into the node frame: v = R * p + t.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
};

// Fits `to[i] ≈ R * from[i] + t`. Fewer than three points, or points that are
// collinear or coincident (in either set), give kTooFewPoints / kDegenerateGeometry;
// NaN gives kNonFiniteInput.
Result<RigidTransform> fit_rigid(Span<const Point3> from_mm, Span<const Point3> to_mm);

// Z-Y-X (yaw-pitch-roll): R = Rz(yaw) * Ry(pitch) * Rx(roll).
Pose6 pose6_from_transform(const RigidTransform& t);
RigidTransform transform_from_pose6(const Pose6& p);

}  // namespace hybridloc::algo
