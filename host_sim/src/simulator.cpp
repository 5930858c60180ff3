// Simulator: construction, scene edits, the two lasers, free-space queries and
// the combined observation for the localizer.
#include "hybridloc/sim/simulator.h"

#include <cmath>
#include <utility>

#include "geometry2d.h"

namespace hybridloc::sim {
namespace {

// A laser with more beams than this (a world built in code with a tiny step) is
// ignored rather than left to run for ever; the world file refuses it.
constexpr double kMaxBeamsPerLaser = 3600.0;

}  // namespace

Simulator::Simulator(World world) : world_(std::move(world)) {
  build_segments();
  build_object_features();
  build_clutter();
}

void Simulator::set_people(std::vector<PersonSpec> people) {
  world_.people = std::move(people);
}

void Simulator::set_object_present(std::size_t object, bool present) {
  if (object < world_.objects.size()) world_.objects[object].present = present;
}

std::vector<algo::Point2> Simulator::scan(const algo::Pose2& robot_in_world, algo::Rng& rng) const {
  std::vector<algo::Point2> out;
  for (const LaserSpec& l : world_.lasers) {
    if (!(l.step_deg > 0.0) || !(l.fov_deg > 0.0) || l.fov_deg / l.step_deg + 1.0 > kMaxBeamsPerLaser)
      continue;
    const algo::Pose2 laser_in_world = algo::compose(robot_in_world, l.mount);
    const double mount_c = std::cos(l.mount.theta_rad), mount_s = std::sin(l.mount.theta_rad);
    const int beams = static_cast<int>(std::floor(l.fov_deg / l.step_deg + 1e-9)) + 1;
    const double first_deg = -0.5 * (beams - 1) * l.step_deg;
    for (int b = 0; b < beams; ++b) {
      const double beam_rad = algo::deg_to_rad(first_deg + b * l.step_deg);  // in the laser frame
      const double a = laser_in_world.theta_rad + beam_rad;
      const double r_true =
          cast_ray(laser_in_world.x_mm, laser_in_world.y_mm, std::cos(a), std::sin(a), l.height_mm);
      if (!(r_true <= l.max_range_mm)) continue;  // no return
      double r = 0.0;
      if (rng.uniform() < l.spurious_rate) {
        r = r_true * (1.0 - rng.uniform());  // uniform in (0, r_true]
      } else {
        r = r_true + rng.normal(0.0, l.noise_sigma_mm);
      }
      if (!(r > 0.0) || r > l.max_range_mm) continue;
      // Point in the laser frame, then in the robot frame through the mount.
      const double lx = r * std::cos(beam_rad), ly = r * std::sin(beam_rad);
      out.push_back(algo::Point2{static_cast<float>(l.mount.x_mm + mount_c * lx - mount_s * ly),
                                 static_cast<float>(l.mount.y_mm + mount_s * lx + mount_c * ly)});
    }
  }
  return out;
}

Status Simulator::observe(const algo::Pose2& robot_in_world, algo::Rng& rng, algo::Observation* obs,
                          std::vector<FeatureTruth>* truth) const {
  if (obs == nullptr) return Status::kInvalidArgument;
  obs->features.clear();
  obs->scan_mm.clear();
  if (truth != nullptr) truth->clear();
  Status status = Status::kOk;
  std::vector<FeatureTruth> all_truth;
  const std::vector<algo::Feature> features =
      observe_features(robot_in_world, rng, truth != nullptr ? &all_truth : nullptr);
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (obs->features.push_back(features[i]) != Status::kOk) {
      status = Status::kCapacityExceeded;
      break;
    }
    if (truth != nullptr) truth->push_back(all_truth[i]);
  }
  for (const algo::Point2& p : scan(robot_in_world, rng)) {
    if (obs->scan_mm.push_back(p) != Status::kOk) {
      status = Status::kCapacityExceeded;
      break;
    }
  }
  return status;
}

bool Simulator::is_free(const Vec2& p, double clearance_mm) const {
  if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm)) return false;
  const double c = clearance_mm > 0.0 ? clearance_mm : 0.0;
  if (p.x_mm - c < 0.0 || p.y_mm - c < 0.0 || p.x_mm + c > world_.width_mm || p.y_mm + c > world_.height_mm) {
    return false;
  }
  for (const Obstacle& o : world_.obstacles) {
    if (o.shape.contains(p)) return false;
    if (detail::distance_to_boundary_mm(o.shape, p) < c) return false;
  }
  for (const PersonSpec& s : world_.people) {
    if (std::hypot(p.x_mm - s.x_mm, p.y_mm - s.y_mm) < s.radius_mm + c) return false;
  }
  return true;
}

int Simulator::region_of(const Vec2& p) const {
  for (std::size_t i = 0; i < world_.nodes.size(); ++i) {
    if (world_.nodes[i].region.contains(p)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace hybridloc::sim
