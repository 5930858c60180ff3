// Vicinity probability of a candidate node (paper eq. 1-2), see docs/recognition.md.
//
// The common objects are put in cyclic order of the bearing atan2(y, x) of their
// scene centroid around the robot; each object's two neighbours are the previous
// and the next one in that order. l_i is the 3D distance from object i to its next
// neighbour, theta_i the 3D angle at object i between the directions to its two
// neighbours, in degrees. The same order (same object identities) is used for the
// node centroids, so both sides compare the same relationships. For two objects
// there is one distance and no angle.
#include <cmath>

#include "hybridloc/algo/recognition.h"

namespace hybridloc::algo {

namespace {

double distance_mm(const Point3& a, const Point3& b) {
  const double dx = static_cast<double>(a.x_mm) - b.x_mm;
  const double dy = static_cast<double>(a.y_mm) - b.y_mm;
  const double dz = static_cast<double>(a.z_mm) - b.z_mm;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Angle at `at` between the directions to `p` and `q`, degrees in [0, 180];
// 0 when a direction has zero length.
double angle_deg(const Point3& at, const Point3& p, const Point3& q) {
  const double ux = static_cast<double>(p.x_mm) - at.x_mm, uy = static_cast<double>(p.y_mm) - at.y_mm,
               uz = static_cast<double>(p.z_mm) - at.z_mm;
  const double vx = static_cast<double>(q.x_mm) - at.x_mm, vy = static_cast<double>(q.y_mm) - at.y_mm,
               vz = static_cast<double>(q.z_mm) - at.z_mm;
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double cross = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double dot = ux * vx + uy * vy + uz * vz;
  return rad_to_deg(std::atan2(cross, dot));
}

}  // namespace

Status vicinity_probability(Span<const Point3> scene_centroids_mm, Span<const Point3> node_centroids_mm,
                            const RecognitionConfig& config, float* probability) {
  if (probability == nullptr) return Status::kInvalidArgument;
  if (scene_centroids_mm.size() != node_centroids_mm.size()) return Status::kInvalidArgument;
  const std::size_t n = scene_centroids_mm.size();
  if (n < 2) return Status::kTooFewPoints;
  if (n > kMaxObjectsPerNode) return Status::kCapacityExceeded;
  HL_TRY(validate_recognition_config(config));
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(scene_centroids_mm[i]) || !is_finite(node_centroids_mm[i])) return Status::kNonFiniteInput;
  }

  // Cyclic order by scene bearing (insertion sort; ties keep input order).
  std::size_t order[kMaxObjectsPerNode];
  double bearing_rad[kMaxObjectsPerNode];
  for (std::size_t i = 0; i < n; ++i) {
    bearing_rad[i] = std::atan2(static_cast<double>(scene_centroids_mm[i].y_mm), scene_centroids_mm[i].x_mm);
    std::size_t k = i;
    while (k > 0 && bearing_rad[order[k - 1]] > bearing_rad[i]) {
      order[k] = order[k - 1];
      --k;
    }
    order[k] = i;
  }

  double z = 0.0;
  if (n == 2) {
    // One distance; "when n_c = 2 the angular difference is ignored".
    z = config.alpha_per_mm * std::fabs(distance_mm(scene_centroids_mm[0], scene_centroids_mm[1]) -
                                        distance_mm(node_centroids_mm[0], node_centroids_mm[1]));
  } else {
    double sum_dl_mm = 0.0, sum_dtheta_deg = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = order[k];
      const std::size_t prev = order[(k + n - 1) % n];
      const std::size_t next = order[(k + 1) % n];
      const Span<const Point3>& s = scene_centroids_mm;
      const Span<const Point3>& m = node_centroids_mm;
      sum_dl_mm += std::fabs(distance_mm(s[i], s[next]) - distance_mm(m[i], m[next]));
      sum_dtheta_deg += std::fabs(angle_deg(s[i], s[prev], s[next]) - angle_deg(m[i], m[prev], m[next]));
    }
    z = config.alpha_per_mm * sum_dl_mm + config.beta_per_deg * sum_dtheta_deg;
  }
  const double lambda = std::exp(-0.5 * static_cast<double>(n));  // exp(n_c)^-0.5
  *probability = static_cast<float>(1.0 / (1.0 + lambda * z));
  return Status::kOk;
}

}  // namespace hybridloc::algo
