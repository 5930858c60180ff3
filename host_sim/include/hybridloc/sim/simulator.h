// Sensor simulation in a World: the two lasers by ray casting, the camera at
// feature level (PCA descriptors with stereo 3D positions), and free-space
// queries for picking test positions.
#pragma once

#include <cstdint>
#include <vector>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/status.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Where each scene feature came from (for tests and reports): the index into
// World::objects, or -1 for clutter.
struct FeatureTruth {
  int object = -1;
  int feature = -1;       // index of the feature on its object
  int direction = 0;      // pan direction that saw it
  float strength = 0.0f;  // rendered camera: the keypoint's SIFT response (0 at feature level)
};

class Simulator {
 public:
  explicit Simulator(World world);

  const World& world() const { return world_; }
  // Scene edits for experiment 2: they keep the precomputed features valid.
  void set_people(std::vector<PersonSpec> people);
  void set_object_present(std::size_t object, bool present);

  // Merged 360° scan in the robot frame from every laser, points in mm;
  // beams without a return (beyond max range) give no point.
  std::vector<algo::Point2> scan(const algo::Pose2& robot_in_world, algo::Rng& rng) const;

  // Scene features in the robot frame from all pan directions.
  std::vector<algo::Feature> observe_features(const algo::Pose2& robot_in_world, algo::Rng& rng,
                                              std::vector<FeatureTruth>* truth = nullptr) const;

  // Both, into the localizer's fixed-capacity observation. kCapacityExceeded if
  // anything did not fit (what fitted is kept).
  Status observe(const algo::Pose2& robot_in_world, algo::Rng& rng, algo::Observation* obs,
                 std::vector<FeatureTruth>* truth = nullptr) const;

  // True when a disc of radius clearance_mm at p is inside the bounds and hits no
  // obstacle or person.
  bool is_free(const Vec2& p, double clearance_mm) const;
  // True when nothing taller than height_mm (walls, tall furniture, people) stands between a and b on
  // the floor plan: the straight line at that height is clear.
  bool in_sight(const Vec2& a, const Vec2& b, double height_mm) const;
  // Index of the first node whose region contains p, or -1.
  int region_of(const Vec2& p) const;

  // The world-frame 3D position and outward normal of object feature k (for tests).
  void object_feature(std::size_t object, int k, double pos_mm[3], double normal[3]) const;
  // The noise-free descriptor of object feature k.
  algo::Descriptor object_descriptor(std::size_t object, int k) const;

  // Number of object surface features, then clutter features (fixed at construction).
  std::size_t object_feature_total() const { return clutter_first_; }
  std::size_t clutter_feature_count() const { return surface_.size() - clutter_first_; }

 private:
  struct SurfaceFeature {
    double pos_mm[3];
    double normal[3];
    algo::Descriptor descriptor;
    int object;  // index into World::objects, -1 for clutter
    int index;   // feature index on its object, or clutter index
  };
  // One obstacle edge with the obstacle's height, for ray casting (world frame).
  struct Segment {
    double ax_mm, ay_mm, bx_mm, by_mm;
    double height_mm;
  };

  void build_segments();
  void build_object_features();
  void build_clutter();
  // Distance along the unit ray from (ox, oy) to the nearest obstacle taller than
  // min_height_mm or person taller than it; INFINITY when nothing is hit.
  double cast_ray(double ox_mm, double oy_mm, double dx, double dy, double min_height_mm) const;
  // True when the straight 3D line from a to b passes through an obstacle or a
  // person (2D crossing where the line is lower than the obstacle). Crossings
  // within end_margin_mm of b are ignored (b lies on a surface).
  bool occluded(const double a_mm[3], const double b_mm[3], double end_margin_mm) const;

  World world_;
  std::vector<SurfaceFeature> surface_;    // object features then clutter, world frame
  std::vector<std::size_t> object_first_;  // index of object i's first feature in surface_
  std::size_t clutter_first_ = 0;
  std::vector<Segment> segments_;
};

}  // namespace hybridloc::sim
