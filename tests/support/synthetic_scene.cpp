#include "support/synthetic_scene.h"

#include <cmath>
#include <vector>

#include "hybridloc/algo/rng.h"

namespace hybridloc::test {

using algo::Point2;
using algo::Point3;
using algo::Pose2;

namespace {

struct Room {
  double x0, y0, x1, y1;  // node frame, mm
};

// Rooms in their node frames: the node point is at the origin.
const Room kRooms[SyntheticWorld::kNodes] = {
    {-2000, -1500, 3000, 2500},
    {-1500, -1000, 4500, 2000},
    {-2000, -1500, 3000, 2500},
};

// A box inside each room so layouts are not pure rectangles.
const Room kBoxes[SyntheticWorld::kNodes] = {
    {1800, 1500, 2600, 2500},
    {3000, -1000, 4500, -300},
    {1800, 1500, 2600, 2500},
};

double cast(const Room& room, const Room& box, double ox, double oy, double a) {
  const double dx = std::cos(a), dy = std::sin(a);
  double best = 1e12;
  auto slab = [&](const Room& r, bool inside) {
    // Ray against the four sides of an axis-aligned rectangle.
    const double xs[2] = {r.x0, r.x1}, ys[2] = {r.y0, r.y1};
    for (double x : xs) {
      if (std::fabs(dx) < 1e-12) continue;
      const double t = (x - ox) / dx;
      const double y = oy + t * dy;
      if (t > 1e-6 && y >= r.y0 && y <= r.y1 && t < best) best = t;
    }
    for (double y : ys) {
      if (std::fabs(dy) < 1e-12) continue;
      const double t = (y - oy) / dy;
      const double x = ox + t * dx;
      if (t > 1e-6 && x >= r.x0 && x <= r.x1 && t < best) best = t;
    }
    (void)inside;
  };
  slab(room, true);
  slab(box, false);
  return best;
}

void scan_from(int node, const Pose2& pose, algo::Rng& rng, VectorRef<Point2>& out) {
  out.clear();
  for (int i = 0; i < 720; ++i) {
    const double a_local = algo::deg_to_rad(-180.0 + 0.5 * i);
    const double r = cast(kRooms[node], kBoxes[node], pose.x_mm, pose.y_mm, pose.theta_rad + a_local) +
                     rng.normal(0.0, 10.0);
    if (r > 8000.0) continue;
    (void)out.push_back(
        Point2{static_cast<float>(r * std::cos(a_local)), static_cast<float>(r * std::sin(a_local))});
  }
}

algo::Descriptor random_descriptor(algo::Rng& rng) {
  algo::Descriptor d;
  double n = 0.0;
  for (float& v : d.v) {
    v = static_cast<float>(rng.normal());
    n += static_cast<double>(v) * v;
  }
  for (float& v : d.v) v = static_cast<float>(v / std::sqrt(n));
  return d;
}

}  // namespace

Status build_synthetic_map(algo::Map* map, std::uint64_t seed) {
  map->clear();
  algo::Rng rng(seed);
  static StaticVector<Point2, algo::kMaxScanPoints> scan;
  static algo::Descriptor shared[SyntheticWorld::kFeaturesPerObject];
  for (auto& d : shared) d = random_descriptor(rng);
  for (int n = 0; n < SyntheticWorld::kNodes; ++n) {
    scan_from(n, Pose2{}, rng, scan);
    const char* names[] = {"room0", "room1", "room2"};
    std::uint16_t idx = 0;
    HL_TRY(map->add_node(names[n], scan.span(), &idx));
    for (int o = 0; o < SyntheticWorld::kObjectsPerNode; ++o) {
      std::vector<algo::Feature> fs(SyntheticWorld::kFeaturesPerObject);
      const Room& room = kRooms[n];
      // Objects stand near the walls, spread around the room.
      const double cx = o % 2 == 0 ? room.x0 + 400 + 1000 * o : room.x1 - 400;
      const double cy = o % 2 == 0 ? room.y1 - 300 : room.y0 + 500 + 600 * o;
      for (int k = 0; k < SyntheticWorld::kFeaturesPerObject; ++k) {
        fs[static_cast<std::size_t>(k)].descriptor =
            (o == 0 && (n == 0 || n == 2)) ? shared[k] : random_descriptor(rng);
        fs[static_cast<std::size_t>(k)].position_mm = Point3{static_cast<float>(cx + rng.uniform(-250, 250)),
                                                             static_cast<float>(cy + rng.uniform(-250, 250)),
                                                             static_cast<float>(rng.uniform(600, 1600))};
      }
      char label[8] = {static_cast<char>('A' + o), static_cast<char>('0' + n), 0};
      if (o == 0 && n == 2) label[0] = 'C';
      if (o == 0 && n == 0) label[0] = 'C';
      HL_TRY(map->add_object(idx, label, Span<const algo::Feature>(fs.data(), fs.size())));
    }
  }
  return map->finalize();
}

void make_synthetic_observation(const algo::Map& map, int node, const Pose2& robot_in_node,
                                std::uint64_t seed, int clutter, algo::Observation* obs) {
  algo::Rng rng(seed);
  obs->features.clear();
  scan_from(node, robot_in_node, rng, obs->scan_mm);
  const Pose2 node_in_robot = algo::inverse(robot_in_node);
  const double c = std::cos(node_in_robot.theta_rad), s = std::sin(node_in_robot.theta_rad);
  for (std::uint16_t o : map.node(static_cast<std::size_t>(node)).objects) {
    for (const algo::Feature& f : map.features_of(o)) {
      algo::Feature g;
      double n2 = 0.0;
      for (std::size_t i = 0; i < algo::kDescriptorDim; ++i) {
        g.descriptor.v[i] = static_cast<float>(f.descriptor.v[i] + rng.normal(0.0, 0.03));
        n2 += static_cast<double>(g.descriptor.v[i]) * g.descriptor.v[i];
      }
      for (float& v : g.descriptor.v) v = static_cast<float>(v / std::sqrt(n2));
      const double x = f.position_mm.x_mm, y = f.position_mm.y_mm;
      g.position_mm = Point3{static_cast<float>(node_in_robot.x_mm + c * x - s * y + rng.normal(0.0, 5.0)),
                             static_cast<float>(node_in_robot.y_mm + s * x + c * y + rng.normal(0.0, 5.0)),
                             static_cast<float>(f.position_mm.z_mm + rng.normal(0.0, 5.0))};
      (void)obs->features.push_back(g);
    }
  }
  for (int k = 0; k < clutter; ++k) {
    algo::Feature g;
    g.descriptor = random_descriptor(rng);
    g.position_mm =
        Point3{static_cast<float>(rng.uniform(-3000, 3000)), static_cast<float>(rng.uniform(-3000, 3000)),
               static_cast<float>(rng.uniform(200, 2000))};
    (void)obs->features.push_back(g);
  }
}

}  // namespace hybridloc::test
