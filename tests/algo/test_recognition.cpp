#include "hybridloc/algo/recognition.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

// A small synthetic world. Objects are clouds of features in a 400 mm cube;
// each object has an appearance (a set of base descriptors); chair-1 and
// chair-2 share one. Nodes see some objects; the map stores each node's objects
// in the node frame with noise. The robot sees some objects in its own frame.
constexpr int kAppearances = 7;
constexpr std::size_t kMaxWorldFeatures = 200;

struct WorldObject {
  const char* label;
  int appearance;
  double x_mm, y_mm, z_mm;
  std::size_t features;
};

enum ObjectId { kA, kB, kC, kChair1, kChair2, kE, kTiny, kBDisplaced, kObjectCount };

// kBDisplaced is B moved 400 mm further from A, along the A -> B direction.
const WorldObject kWorld[kObjectCount] = {
    {"A", 0, 3000.0, 1000.0, 800.0, 24},        {"B", 1, 1000.0, 3200.0, 1200.0, 24},
    {"C", 2, -2200.0, 1500.0, 600.0, 24},       {"chair-1", 3, 200.0, -2600.0, 450.0, 24},
    {"chair-2", 3, 3800.0, -1800.0, 450.0, 24}, {"E", 4, -3000.0, -2500.0, 1000.0, 24},
    {"tiny", 5, 2000.0, -500.0, 700.0, 8},      {"B", 1, 730.9, 3496.0, 1200.0, 24},
};

Descriptor g_appearance[kAppearances][kMaxWorldFeatures];
Point3 g_world_mm[kObjectCount][kMaxWorldFeatures];  // world positions of each object's features

Map g_map;
Observation g_obs;
Recognizer g_recognizer;
RecognitionResult g_result;
Feature g_features[kMaxWorldFeatures];
int g_map_world_object[kMaxObjects];          // map object -> world object
int g_scene_world_object[kMaxSceneFeatures];  // scene feature -> world object (-1 clutter)
int g_scene_feature_k[kMaxSceneFeatures];

Descriptor random_unit(Rng& rng) {
  Descriptor d;
  double n2 = 0.0;
  for (float& v : d.v) {
    v = static_cast<float>(rng.normal());
    n2 += static_cast<double>(v) * v;
  }
  for (float& v : d.v) v = static_cast<float>(v / std::sqrt(n2));
  return d;
}

Descriptor noisy(const Descriptor& base, double sigma, Rng& rng) {
  Descriptor d = base;
  double n2 = 0.0;
  for (float& v : d.v) {
    v += static_cast<float>(rng.normal(0.0, sigma));
    n2 += static_cast<double>(v) * v;
  }
  for (float& v : d.v) v = static_cast<float>(v / std::sqrt(n2));
  return d;
}

// A point given in the world, expressed in the frame of `pose` (a planar pose in
// the world, z unchanged), with Gaussian noise.
Point3 world_to_frame(const Pose2& pose, const Point3& p, double noise_mm, Rng& rng) {
  const double dx = p.x_mm - pose.x_mm, dy = p.y_mm - pose.y_mm;
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  return Point3{static_cast<float>(c * dx + s * dy + rng.normal(0.0, noise_mm)),
                static_cast<float>(-s * dx + c * dy + rng.normal(0.0, noise_mm)),
                static_cast<float>(p.z_mm + rng.normal(0.0, noise_mm))};
}

void make_world(Rng& rng) {
  for (auto& appearance : g_appearance) {
    for (Descriptor& d : appearance) d = random_unit(rng);
  }
  for (int o = 0; o < kObjectCount; ++o) {
    for (std::size_t k = 0; k < kWorld[o].features; ++k) {
      g_world_mm[o][k] = Point3{static_cast<float>(kWorld[o].x_mm + rng.uniform(-200.0, 200.0)),
                                static_cast<float>(kWorld[o].y_mm + rng.uniform(-200.0, 200.0)),
                                static_cast<float>(kWorld[o].z_mm + rng.uniform(-200.0, 200.0))};
    }
  }
  // The displaced B is B's cloud shifted rigidly.
  for (std::size_t k = 0; k < kWorld[kB].features; ++k) {
    g_world_mm[kBDisplaced][k] = g_world_mm[kB][k];
    g_world_mm[kBDisplaced][k].x_mm += static_cast<float>(kWorld[kBDisplaced].x_mm - kWorld[kB].x_mm);
    g_world_mm[kBDisplaced][k].y_mm += static_cast<float>(kWorld[kBDisplaced].y_mm - kWorld[kB].y_mm);
  }
}

// A 4 m square room around the node (its spatial layout).
Status add_node(const char* name, std::uint16_t* index) {
  Point2 scan[160];
  for (int i = 0; i < 40; ++i) {
    const float t = -2000.0f + 100.0f * static_cast<float>(i);
    scan[i] = Point2{2000.0f, t};
    scan[40 + i] = Point2{-2000.0f, t};
    scan[80 + i] = Point2{t, 2000.0f};
    scan[120 + i] = Point2{t, -2000.0f};
  }
  return g_map.add_node(name, Span<const Point2>(scan, 160), index);
}

void add_object(std::uint16_t node, const Pose2& node_pose, int object, Rng& rng) {
  const WorldObject& w = kWorld[object];
  for (std::size_t k = 0; k < w.features; ++k) {
    g_features[k].descriptor = noisy(g_appearance[w.appearance][k], 0.02, rng);
    g_features[k].position_mm = world_to_frame(node_pose, g_world_mm[object][k], 5.0, rng);
  }
  std::uint16_t index = 0;
  CHECK(g_map.add_object(node, w.label, Span<const Feature>(g_features, w.features), &index) == Status::kOk);
  g_map_world_object[index] = object;
}

const Pose2 kNodePose[5] = {{0.0, 0.0, 0.0},
                            {2500.0, 500.0, kPi / 2},
                            {-2500.0, 0.0, kPi},
                            {0.0, 2000.0, -kPi / 4},
                            {-1000.0, -1500.0, kPi / 3}};
const Pose2 kRobotPose{600.0, 200.0, deg_to_rad(30.0)};

// n0: A, B, C, chair-1, chair-2, tiny; n1: A, B, E; n2: C, E;
// n3: A and a B moved 400 mm away from A (a wrong configuration);
// n4: A, C and the moved B (two objects where they are, one that disagrees), its
// features drawn from a generator of its own so that the other nodes and the scene
// stay as they were.
void make_map(Rng& rng) {
  g_map.clear();
  const int objects[4][6] = {{kA, kB, kC, kChair1, kChair2, kTiny},
                             {kA, kB, kE, -1, -1, -1},
                             {kC, kE, -1, -1, -1, -1},
                             {kA, kBDisplaced, -1, -1, -1, -1}};
  const char* names[4] = {"n0", "n1", "n2", "n3"};
  for (int n = 0; n < 4; ++n) {
    std::uint16_t node = 0;
    CHECK(add_node(names[n], &node) == Status::kOk);
    for (int o : objects[n]) {
      if (o >= 0) add_object(node, kNodePose[n], o, rng);
    }
  }
  Rng own(41);
  std::uint16_t n4 = 0;
  CHECK(add_node("n4", &n4) == Status::kOk);
  for (int o : {kA, kC, kBDisplaced}) add_object(n4, kNodePose[4], o, own);
  CHECK(g_map.finalize() == Status::kOk);
}

void add_scene_object(int object, Rng& rng) {
  const WorldObject& w = kWorld[object];
  for (std::size_t k = 0; k < w.features; ++k) {
    Feature f;
    f.descriptor = noisy(g_appearance[w.appearance][k], 0.02, rng);
    f.position_mm = world_to_frame(kRobotPose, g_world_mm[object][k], 10.0, rng);
    g_scene_world_object[g_obs.features.size()] = object;
    g_scene_feature_k[g_obs.features.size()] = static_cast<int>(k);
    CHECK(g_obs.features.push_back(f) == Status::kOk);
  }
}

void add_clutter(std::size_t count, Rng& rng) {
  for (std::size_t i = 0; i < count; ++i) {
    Feature f;
    f.descriptor = random_unit(rng);
    f.position_mm = Point3{static_cast<float>(rng.uniform(-4000.0, 4000.0)),
                           static_cast<float>(rng.uniform(-4000.0, 4000.0)),
                           static_cast<float>(rng.uniform(0.0, 2500.0))};
    g_scene_world_object[g_obs.features.size()] = -1;
    CHECK(g_obs.features.push_back(f) == Status::kOk);
  }
}

// The robot sees A, B, C, chair-1 and the small non-landmark object, plus 300 clutter features.
void make_scene(Rng& rng) {
  g_obs.features.clear();
  g_obs.scan_mm.clear();
  for (int o : {kA, kB, kC, kChair1, kTiny}) add_scene_object(o, rng);
  add_clutter(300, rng);
}

const NodeRecognition* find_node(std::uint16_t node) {
  for (const NodeRecognition& r : g_result.nodes) {
    if (r.node == node) return &r;
  }
  return nullptr;
}

// The world objects recognized in a node, as a bit set.
unsigned common_set(const NodeRecognition& r) {
  unsigned bits = 0;
  for (std::uint16_t o : r.common_objects) bits |= 1u << g_map_world_object[o];
  return bits;
}

// Fraction of a node's matches that pair a scene feature with its own model feature.
double true_match_fraction(const NodeRecognition& r) {
  std::size_t good = 0;
  for (const FeatureMatch& m : r.matches) {
    const MapObject& mo = g_map.object(m.object);
    const int k = static_cast<int>(m.map_feature - mo.first_feature);
    const bool same_object = g_scene_world_object[m.scene_feature] == g_map_world_object[m.object];
    good += same_object && g_scene_feature_k[m.scene_feature] == k ? 1 : 0;
  }
  return r.matches.empty() ? 0.0 : static_cast<double>(good) / static_cast<double>(r.matches.size());
}

bool has_label(const char* text) {
  for (const Label& l : g_result.recognized_labels) {
    if (std::strcmp(l.text, text) == 0) return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(Recognition){void setup() override{Rng rng(31);
make_world(rng);
make_map(rng);
make_scene(rng);
}
}
;

TEST(Recognition, FindsTheCommonObjectsOfEachNode) {
  test::HeapGuard guard;
  const Status s = g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result);
  LONGS_EQUAL(0, guard.stop());
  CHECK(s == Status::kOk);
  LONGS_EQUAL(0, g_result.correspondence_overflows);

  // n0: the chair where it is, not its twin elsewhere; not the 8-feature object.
  const NodeRecognition* n0 = find_node(0);
  CHECK(n0 != nullptr);
  LONGS_EQUAL((1u << kA) | (1u << kB) | (1u << kC) | (1u << kChair1), common_set(*n0));
  CHECK(n0->has_vicinity);
  CHECK(n0->vicinity_probability > 0.9f);
  CHECK(n0->candidate);
  CHECK(n0->matches.size() >= 4 * 20);  // of the 4 x 24 true correspondences
  CHECK(true_match_fraction(*n0) >= 0.97);

  // n1: A and B in another frame.
  const NodeRecognition* n1 = find_node(1);
  CHECK(n1 != nullptr);
  LONGS_EQUAL((1u << kA) | (1u << kB), common_set(*n1));
  CHECK(n1->has_vicinity);
  CHECK(n1->vicinity_probability > 0.8f);
  CHECK(n1->candidate);
  CHECK(true_match_fraction(*n1) >= 0.97);

  // n2: only C: no vicinity probability, kept as a candidate.
  const NodeRecognition* n2 = find_node(2);
  CHECK(n2 != nullptr);
  LONGS_EQUAL(1u << kC, common_set(*n2));
  CHECK_FALSE(n2->has_vicinity);
  CHECK(n2->candidate);

  // Labels over all nodes: A, B, C, chair-1 once each.
  LONGS_EQUAL(4, g_result.recognized_labels.size());
  CHECK(has_label("A") && has_label("B") && has_label("C") && has_label("chair-1"));
}

TEST(Recognition, WrongConfigurationIsNotACandidateWithBothObjects) {
  // n3 holds A and a B 400 mm further from A than the real one. With the
  // default gates the two cannot both be matched with a high vicinity.
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kOk);
  const NodeRecognition* n3 = find_node(3);
  CHECK(n3 != nullptr);
  const bool both = n3->common_objects.size() == 2;
  CHECK_FALSE(both && n3->candidate);
}

TEST(Recognition, WrongConfigurationGetsALowVicinityProbability) {
  // With lenient pairwise gates (as for noisy stereo) spectral matching accepts
  // the displaced B together with A; the vicinity probability then drops the
  // node: z = 0.01 * ~400 mm, lambda = exp(-1), p = 1 / (1 + 0.368 * 4) = ~0.40.
  RecognitionConfig lenient;
  lenient.pair_sigma_mm = 250.0f;
  lenient.pair_max_diff_mm = 750.0f;
  lenient.depth_sigma_mm_at_1m = 0.0f;
  CHECK(g_recognizer.recognize(g_map, g_obs, lenient, &g_result) == Status::kOk);
  const NodeRecognition* n3 = find_node(3);
  CHECK(n3 != nullptr);
  LONGS_EQUAL((1u << kA) | (1u << kBDisplaced), common_set(*n3));
  CHECK(n3->has_vicinity);
  DOUBLES_EQUAL(0.40, n3->vicinity_probability, 0.05);
  CHECK_FALSE(n3->candidate);
  // The right configuration stays a candidate under the same gates.
  const NodeRecognition* n1 = find_node(1);
  CHECK(n1 != nullptr);
  CHECK(n1->candidate);
  CHECK(n1->vicinity_probability > 0.8f);
}

TEST(Recognition, AnObjectThatDisagreesIsDroppedWhenTheOthersAgree) {
  // Under the same lenient gates n4's A, C and the moved B are all matched; with all
  // three the arrangement disagrees (p below 0.5), without B it agrees: n4 stays a
  // candidate with A and C, B's matches are gone.
  RecognitionConfig lenient;
  lenient.pair_sigma_mm = 250.0f;
  lenient.pair_max_diff_mm = 750.0f;
  lenient.depth_sigma_mm_at_1m = 0.0f;
  CHECK(g_recognizer.recognize(g_map, g_obs, lenient, &g_result) == Status::kOk);
  const NodeRecognition* n4 = find_node(4);
  CHECK(n4 != nullptr);
  LONGS_EQUAL(1, n4->objects_dropped);
  LONGS_EQUAL((1u << kA) | (1u << kC), common_set(*n4));
  CHECK(n4->candidate);
  CHECK(n4->vicinity_probability > 0.8f);
  for (const FeatureMatch& m : n4->matches) CHECK(g_map_world_object[m.object] != kBDisplaced);
  CHECK(n4->matches.size() >= 2 * 20);
  // Two objects that disagree are not rescued: n3 is still dropped (the test above).
  const NodeRecognition* n3 = find_node(3);
  CHECK(n3 != nullptr);
  CHECK_FALSE(n3->candidate);
  LONGS_EQUAL(0, n3->objects_dropped);
}

TEST(Recognition, ClutterOnlyGivesNoCandidates) {
  Rng rng(32);
  g_obs.features.clear();
  add_clutter(400, rng);
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kNoCandidates);
  CHECK(g_result.nodes.empty());
  CHECK(g_result.recognized_labels.empty());
}

TEST(Recognition, BadInputsAreErrors) {
  RecognitionConfig bad;
  bad.ratio_test = 0.0f;
  CHECK(g_recognizer.recognize(g_map, g_obs, bad, &g_result) == Status::kInvalidArgument);
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), nullptr) == Status::kInvalidArgument);

  g_obs.features[7].descriptor.v[3] = std::numeric_limits<float>::quiet_NaN();
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kNonFiniteInput);
  g_obs.features[7].descriptor.v[3] = 0.0f;
  g_obs.features[9].position_mm.z_mm = std::numeric_limits<float>::infinity();
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kNonFiniteInput);

  g_obs.features.clear();
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kEmptyInput);

  Rng rng(33);
  make_scene(rng);
  std::uint16_t node = 0;
  CHECK(add_node("late", &node) == Status::kOk);  // adding a node un-finalizes the map
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kMapNotFinalized);
  g_map.clear();
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kNoNodes);
}

TEST(Recognition, TooManyCorrespondencesKeepTheBestAndCount) {
  // One node with three fully visible 200-feature objects: 600 candidate
  // correspondences for a 512-slot matcher. 88 are dropped and counted; the
  // objects are still recognized.
  Rng rng(34);
  g_map.clear();
  std::uint16_t node = 0;
  CHECK(add_node("big", &node) == Status::kOk);
  g_obs.features.clear();
  for (int i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < 200; ++k) {
      const Descriptor base = random_unit(rng);
      const Point3 p{static_cast<float>(1500.0 * (i - 1) + rng.uniform(-300.0, 300.0)),
                     static_cast<float>(2500.0 + rng.uniform(-300.0, 300.0)),
                     static_cast<float>(800.0 + rng.uniform(-300.0, 300.0))};
      g_features[k].descriptor = noisy(base, 0.02, rng);
      g_features[k].position_mm = p;
      Feature f;
      f.descriptor = noisy(base, 0.02, rng);
      f.position_mm = p;
      CHECK(g_obs.features.push_back(f) == Status::kOk);
    }
    const char* labels[3] = {"P", "Q", "R"};
    CHECK(g_map.add_object(node, labels[i], Span<const Feature>(g_features, 200)) == Status::kOk);
  }
  CHECK(g_map.finalize() == Status::kOk);
  CHECK(g_recognizer.recognize(g_map, g_obs, RecognitionConfig(), &g_result) == Status::kOk);
  LONGS_EQUAL(88, g_result.correspondence_overflows);
  LONGS_EQUAL(1, g_result.nodes.size());
  LONGS_EQUAL(3, g_result.nodes[0].common_objects.size());
  CHECK(g_result.nodes[0].matches.size() >= 480);
}
