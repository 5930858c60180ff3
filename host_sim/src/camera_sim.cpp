// The stereo camera at feature level: surface features generated once from each
// object's appearance seed and from the clutter seed, then seen from the 8 pan
// directions with detection, descriptor and stereo noise.
#include <algorithm>
#include <cmath>

#include "geometry2d.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {
namespace {

// Seeds of the appearance streams are salted so that an object seed and the
// clutter seed never produce the same stream.
constexpr std::uint64_t kObjectSalt = 0x4F424A4543540000ull;   // "OBJECT"
constexpr std::uint64_t kClutterSalt = 0x434C555454455200ull;  // "CLUTTER"
// Features stay this far (fraction of the face size) from a face's edges.
constexpr double kFaceInset = 0.05;
// Clutter is placed up to this height on an obstacle's sides, mm.
constexpr double kClutterMaxHeightMm = 2500.0;
// Upper bound on clutter features, whatever the world file says.
constexpr std::size_t kMaxClutterFeatures = 200000;
// A stereo match needs at least this disparity (about 120 m with the defaults).
constexpr double kMinDisparityPx = 0.5;
// Obstacle crossings this close to the feature are its own surface.
constexpr double kSurfaceMarginMm = 1.0;

algo::Descriptor random_unit_descriptor(algo::Rng& rng) {
  algo::Descriptor d;
  double norm2 = 0.0;
  double v[algo::kDescriptorDim];
  do {
    norm2 = 0.0;
    for (double& x : v) {
      x = rng.normal();
      norm2 += x * x;
    }
  } while (norm2 < 1e-12);
  const double inv = 1.0 / std::sqrt(norm2);
  for (std::size_t i = 0; i < algo::kDescriptorDim; ++i) d.v[i] = static_cast<float>(v[i] * inv);
  return d;
}

// A feature on the object in its own frame (origin at the footprint centre at
// base height, x forward, y left, z up).
struct LocalFeature {
  double pos[3];
  double normal[3];
};

LocalFeature random_local_feature(const ObjectSpec& o, algo::Rng& rng) {
  const double w = o.width_mm, d = o.depth_mm, h = o.height_mm;
  int face = 0;  // 0 +x, 1 -x, 2 +y, 3 -y, 4 top
  if (o.kind == ObjectKind::kBox) {
    const double areas[5] = {w * h, w * h, d * h, d * h, w * d};
    const double total = areas[0] + areas[1] + areas[2] + areas[3] + areas[4];
    double pick = rng.uniform() * total;
    face = 4;
    for (int f = 0; f < 5; ++f) {
      if (pick < areas[f]) {
        face = f;
        break;
      }
      pick -= areas[f];
    }
  }
  const double a = rng.uniform(kFaceInset, 1.0 - kFaceInset) - 0.5;  // across the face, in (-0.5, 0.5)
  const double b = rng.uniform(kFaceInset, 1.0 - kFaceInset);        // up the face (or along x on top)
  LocalFeature f{};
  switch (face) {
    case 0:
      f = {{0.5 * d, a * w, b * h}, {1, 0, 0}};
      break;
    case 1:
      f = {{-0.5 * d, -a * w, b * h}, {-1, 0, 0}};
      break;
    case 2:
      f = {{-a * d, 0.5 * w, b * h}, {0, 1, 0}};
      break;
    case 3:
      f = {{a * d, -0.5 * w, b * h}, {0, -1, 0}};
      break;
    default:
      f = {{(b - 0.5) * d, a * w, h}, {0, 0, 1}};
      break;
  }
  return f;
}

}  // namespace

void Simulator::build_object_features() {
  surface_.clear();
  object_first_.clear();
  for (std::size_t i = 0; i < world_.objects.size(); ++i) {
    const ObjectSpec& o = world_.objects[i];
    object_first_.push_back(surface_.size());
    algo::Rng rng(kObjectSalt ^ o.appearance_seed);
    const double c = std::cos(o.yaw_rad), s = std::sin(o.yaw_rad);
    // Clamped to what a map object can hold, whatever a world built in code says.
    const int count = std::clamp(o.feature_count, 0, static_cast<int>(algo::kMaxFeaturesPerObject));
    for (int k = 0; k < count; ++k) {
      const LocalFeature lf = random_local_feature(o, rng);
      SurfaceFeature f{};
      f.pos_mm[0] = o.x_mm + c * lf.pos[0] - s * lf.pos[1];
      f.pos_mm[1] = o.y_mm + s * lf.pos[0] + c * lf.pos[1];
      f.pos_mm[2] = o.base_z_mm + lf.pos[2];
      f.normal[0] = c * lf.normal[0] - s * lf.normal[1];
      f.normal[1] = s * lf.normal[0] + c * lf.normal[1];
      f.normal[2] = lf.normal[2];
      f.descriptor = random_unit_descriptor(rng);
      f.object = static_cast<int>(i);
      f.index = k;
      surface_.push_back(f);
    }
  }
  object_first_.push_back(surface_.size());
  clutter_first_ = surface_.size();
}

void Simulator::build_clutter() {
  surface_.resize(clutter_first_);
  algo::Rng rng(kClutterSalt ^ world_.clutter_seed);
  const double per_mm = world_.camera.clutter_per_m / 1000.0;
  int index = 0;
  for (const Obstacle& o : world_.obstacles) {
    const std::vector<Vec2>& v = o.shape.vertices_mm;
    const std::size_t n = v.size();
    if (n < 3) continue;
    const double orientation = detail::signed_area_mm2(o.shape) >= 0.0 ? 1.0 : -1.0;
    const double top_mm = std::min(o.height_mm, kClutterMaxHeightMm);
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const double ex = v[i].x_mm - v[j].x_mm, ey = v[i].y_mm - v[j].y_mm;
      const double len = std::hypot(ex, ey);
      if (len <= 0.0) continue;
      // Outward normal: right of the edge direction for a counter-clockwise polygon.
      const double nx = orientation * ey / len, ny = -orientation * ex / len;
      const int count = static_cast<int>(std::floor(len * per_mm + rng.uniform()));
      for (int k = 0; k < count; ++k) {
        if (surface_.size() - clutter_first_ >= kMaxClutterFeatures) return;
        const double t = rng.uniform();
        SurfaceFeature f{};
        f.pos_mm[0] = v[j].x_mm + t * ex;
        f.pos_mm[1] = v[j].y_mm + t * ey;
        f.pos_mm[2] = rng.uniform(0.0, top_mm);
        f.normal[0] = nx;
        f.normal[1] = ny;
        f.normal[2] = 0.0;
        f.descriptor = random_unit_descriptor(rng);
        f.object = -1;
        f.index = index++;
        surface_.push_back(f);
      }
    }
  }
}

std::vector<algo::Feature> Simulator::observe_features(const algo::Pose2& robot_in_world, algo::Rng& rng,
                                                       std::vector<FeatureTruth>* truth) const {
  std::vector<algo::Feature> out;
  if (truth != nullptr) truth->clear();
  const CameraSpec& cam = world_.camera;
  const int directions = std::max(1, cam.directions);
  const double c = std::cos(robot_in_world.theta_rad), s = std::sin(robot_in_world.theta_rad);
  const double cam_w[3] = {robot_in_world.x_mm, robot_in_world.y_mm, cam.height_mm};
  const double half_hfov = 0.5 * algo::deg_to_rad(cam.hfov_deg);
  const double tan_half_vfov = std::tan(0.5 * algo::deg_to_rad(cam.vfov_deg));
  const double cos_max_incidence = std::cos(algo::deg_to_rad(cam.max_incidence_deg));

  // 1. Geometry (no randomness): which direction sees which feature, in camera
  //    coordinates x right, y down, z forward.
  struct Seen {
    std::size_t feature;
    double x, y, z;
  };
  std::vector<std::vector<Seen>> per_direction(static_cast<std::size_t>(directions));
  for (std::size_t i = 0; i < surface_.size(); ++i) {
    const SurfaceFeature& f = surface_[i];
    if (f.object >= 0 && !world_.objects[static_cast<std::size_t>(f.object)].present) continue;
    const double vx = cam_w[0] - f.pos_mm[0], vy = cam_w[1] - f.pos_mm[1], vz = cam_w[2] - f.pos_mm[2];
    const double dist = std::sqrt(vx * vx + vy * vy + vz * vz);
    if (!(dist > 0.0)) continue;
    if (f.normal[0] * vx + f.normal[1] * vy + f.normal[2] * vz < cos_max_incidence * dist) continue;
    const double dxw = f.pos_mm[0] - cam_w[0], dyw = f.pos_mm[1] - cam_w[1];
    const double xr = c * dxw + s * dyw, yr = -s * dxw + c * dyw;  // robot frame
    const double rho = std::hypot(xr, yr);
    const double bearing = std::atan2(yr, xr);
    const double y_cam = -(f.pos_mm[2] - cam.height_mm);
    bool any = false;
    Seen seen[64];
    int seen_dir[64];
    int n_seen = 0;
    for (int k = 0; k < directions && n_seen < 64; ++k) {
      const double off = algo::wrap_angle_rad(bearing - 2.0 * algo::kPi * k / directions);
      if (std::fabs(off) > half_hfov) continue;
      const double z_cam = rho * std::cos(off);
      if (!(z_cam > 0.0) || z_cam > cam.max_range_mm) continue;
      if (std::fabs(y_cam) > z_cam * tan_half_vfov) continue;
      seen[n_seen] = Seen{i, -rho * std::sin(off), y_cam, z_cam};
      seen_dir[n_seen++] = k;
      any = true;
    }
    if (!any || occluded(cam_w, f.pos_mm, kSurfaceMarginMm)) continue;
    for (int j = 0; j < n_seen; ++j) per_direction[static_cast<std::size_t>(seen_dir[j])].push_back(seen[j]);
  }

  // 2. Measurement, direction by direction as the images come in.
  const double fb = cam.focal_px * cam.baseline_mm;
  for (int k = 0; k < directions; ++k) {
    const double phi = 2.0 * algo::kPi * k / directions;
    const double cp = std::cos(phi), sp = std::sin(phi);
    for (const Seen& v : per_direction[static_cast<std::size_t>(k)]) {
      if (rng.uniform() >= cam.detection_probability) continue;
      const double u_px = cam.focal_px * v.x / v.z + rng.normal(0.0, cam.pixel_noise_px);
      const double v_px = cam.focal_px * v.y / v.z + rng.normal(0.0, cam.pixel_noise_px);
      const double d_px = fb / v.z + rng.normal(0.0, cam.disparity_noise_px);
      algo::Descriptor desc = surface_[v.feature].descriptor;
      double norm2 = 0.0;
      double noisy[algo::kDescriptorDim];
      for (std::size_t j = 0; j < algo::kDescriptorDim; ++j) {
        noisy[j] = desc.v[j] + rng.normal(0.0, cam.descriptor_noise);
        norm2 += noisy[j] * noisy[j];
      }
      if (d_px < kMinDisparityPx) continue;  // no stereo match
      if (norm2 > 1e-12) {
        const double inv = 1.0 / std::sqrt(norm2);
        for (std::size_t j = 0; j < algo::kDescriptorDim; ++j) desc.v[j] = static_cast<float>(noisy[j] * inv);
      }
      const double z = fb / d_px;
      const double x = u_px * z / cam.focal_px;
      const double y = v_px * z / cam.focal_px;
      // Camera (x right, y down, z forward) -> robot (x forward, y left, z up).
      const double fwd = z, left = -x;
      algo::Feature feature;
      feature.descriptor = desc;
      feature.position_mm =
          algo::Point3{static_cast<float>(cp * fwd - sp * left), static_cast<float>(sp * fwd + cp * left),
                       static_cast<float>(cam.height_mm - y)};
      out.push_back(feature);
      if (truth != nullptr) {
        const SurfaceFeature& f = surface_[v.feature];
        truth->push_back(FeatureTruth{f.object, f.index, k});
      }
    }
  }
  return out;
}

void Simulator::object_feature(std::size_t object, int k, double pos_mm[3], double normal[3]) const {
  for (int j = 0; j < 3; ++j) {
    if (pos_mm != nullptr) pos_mm[j] = 0.0;
    if (normal != nullptr) normal[j] = 0.0;
  }
  if (object >= world_.objects.size() || k < 0) return;
  const std::size_t i = object_first_[object] + static_cast<std::size_t>(k);
  if (i >= object_first_[object + 1]) return;
  for (int j = 0; j < 3; ++j) {
    if (pos_mm != nullptr) pos_mm[j] = surface_[i].pos_mm[j];
    if (normal != nullptr) normal[j] = surface_[i].normal[j];
  }
}

algo::Descriptor Simulator::object_descriptor(std::size_t object, int k) const {
  if (object >= world_.objects.size() || k < 0) return algo::Descriptor();
  const std::size_t i = object_first_[object] + static_cast<std::size_t>(k);
  if (i >= object_first_[object + 1]) return algo::Descriptor();
  return surface_[i].descriptor;
}

}  // namespace hybridloc::sim
