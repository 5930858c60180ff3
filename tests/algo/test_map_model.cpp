#include "hybridloc/algo/map_model.h"

#include <cmath>
#include <limits>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
Map g_map;  // a Map is megabytes: static storage

Feature feature_at(float x, float y, float z) {
  Feature f;
  f.position_mm = Point3{x, y, z};
  f.descriptor.v[0] = 1.0f;
  return f;
}
}  // namespace

TEST_GROUP(MapModel){void setup() override{g_map.clear();
}
}
;

TEST(MapModel, EmptyMapDoesNotFinalize) {
  CHECK(g_map.finalize() == Status::kNoNodes);
}

TEST(MapModel, NodeWithoutScanIsRejected) {
  CHECK(g_map.add_node("n0", Span<const Point2>()) == Status::kEmptyInput);
}

TEST(MapModel, NanScanIsRejected) {
  Point2 scan[2] = {{1000.0f, 0.0f}, {std::numeric_limits<float>::quiet_NaN(), 0.0f}};
  CHECK(g_map.add_node("n0", Span<const Point2>(scan, 2)) == Status::kNonFiniteInput);
}

TEST(MapModel, ObjectCentroidIsMeanOfFeatures) {
  Point2 scan[1] = {{1000.0f, 0.0f}};
  std::uint16_t node = 99, obj = 99;
  CHECK(g_map.add_node("n0", Span<const Point2>(scan, 1), &node) == Status::kOk);
  Feature fs[2] = {feature_at(0, 0, 0), feature_at(100, 200, 300)};
  CHECK(g_map.add_object(node, "A", Span<const Feature>(fs, 2), &obj) == Status::kOk);
  LONGS_EQUAL(0, obj);
  DOUBLES_EQUAL(50.0, g_map.object(obj).centroid_mm.x_mm, 1e-4);
  DOUBLES_EQUAL(150.0, g_map.object(obj).centroid_mm.z_mm, 1e-4);
  LONGS_EQUAL(2, g_map.features_of(obj).size());
  LONGS_EQUAL(1, g_map.node(node).objects.size());
}

TEST(MapModel, ObjectOnMissingNodeIsOutOfRange) {
  Feature f = feature_at(0, 0, 0);
  CHECK(g_map.add_object(3, "A", Span<const Feature>(&f, 1)) == Status::kOutOfRange);
}

TEST(MapModel, TooManyNodesIsCountedOverflow) {
  Point2 scan[1] = {{1000.0f, 0.0f}};
  for (std::size_t i = 0; i < kMaxNodes; ++i)
    CHECK(g_map.add_node("n", Span<const Point2>(scan, 1)) == Status::kOk);
  CHECK(g_map.add_node("n", Span<const Point2>(scan, 1)) == Status::kCapacityExceeded);
  LONGS_EQUAL(1, g_map.overflow_count());
}

TEST(MapModel, RelativePoseComposesAlongTheGraph) {
  Point2 scan[1] = {{1000.0f, 0.0f}};
  for (int i = 0; i < 3; ++i) CHECK(g_map.add_node("n", Span<const Point2>(scan, 1)) == Status::kOk);
  CHECK(g_map.add_edge(0, 1, Pose2{1000.0, 0.0, kPi / 2}) == Status::kOk);
  CHECK(g_map.add_edge(2, 1, Pose2{0.0, -500.0, 0.0}) == Status::kOk);  // node 1 in node 2
  Pose2 p;
  CHECK(g_map.relative_pose(0, 2, &p) == Status::kOk);
  // node 2 in node 1 is (0, +500, 0); through node 1 rotated by 90°: (1000 - 500, 0).
  DOUBLES_EQUAL(500.0, p.x_mm, 1e-6);
  DOUBLES_EQUAL(0.0, p.y_mm, 1e-6);
  DOUBLES_EQUAL(kPi / 2, p.theta_rad, 1e-9);
}

TEST(MapModel, OneObjectSeenFromTwoNodesIsNoTwinAndOneLabelAtTwoPlacesIs) {
  // Nodes 2 m apart (an arc joins them); poster P seen from both at one place of the map; lamp L
  // in both at places 3 m apart.
  Point2 scan[1] = {{1000.0f, 0.0f}};
  CHECK(g_map.add_node("a", Span<const Point2>(scan, 1)) == Status::kOk);
  CHECK(g_map.add_node("b", Span<const Point2>(scan, 1)) == Status::kOk);
  CHECK(g_map.add_edge(0, 1, Pose2{2000.0, 0.0, 0.0}) == Status::kOk);
  Feature p_from_a[1] = {feature_at(1000, 500, 1000)}, p_from_b[1] = {feature_at(-1000, 600, 1000)};
  Feature l_in_a[1] = {feature_at(500, -500, 500)}, l_in_b[1] = {feature_at(1500, -500, 500)};
  // P and L look different (orthogonal descriptors), so only labels and places decide.
  for (Feature* f : {&l_in_a[0], &l_in_b[0]}) {
    f->descriptor.v[0] = 0.0f;
    f->descriptor.v[1] = 1.0f;
  }
  CHECK(g_map.add_object(0, "P", Span<const Feature>(p_from_a, 1)) == Status::kOk);
  CHECK(g_map.add_object(1, "P", Span<const Feature>(p_from_b, 1)) == Status::kOk);
  CHECK(g_map.add_object(0, "L", Span<const Feature>(l_in_a, 1)) == Status::kOk);
  CHECK(g_map.add_object(1, "L", Span<const Feature>(l_in_b, 1)) == Status::kOk);
  CHECK(!g_map.has_twin(2));  // not known before finalize()
  CHECK(g_map.finalize() == Status::kOk);
  CHECK(!g_map.has_twin(0));
  CHECK(!g_map.has_twin(1));
  CHECK(g_map.has_twin(2));
  LONGS_EQUAL(3, g_map.twin_of(2));
  CHECK(g_map.has_twin(3));
  LONGS_EQUAL(-1, g_map.twin_of(0));
}
