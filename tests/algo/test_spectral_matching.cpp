#include <cmath>
#include <limits>

#include "hybridloc/algo/recognition.h"
#include "hybridloc/algo/rigid_fit.h"
#include "hybridloc/algo/rng.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

SpectralMatcher g_matcher;  // a megabyte of affinity matrix: static storage
constexpr std::size_t kPoints = 200;
Point3 g_a[kPoints];  // scene, robot frame
Point3 g_b[kPoints];  // model, node frame
StaticVector<Correspondence, kMaxCorrespondences + 1> g_candidates;
StaticVector<std::uint16_t, kMaxCorrespondences> g_kept;

Point3 apply(const RigidTransform& t, const Point3& p) {
  const Eigen::Vector3d v = t.rotation * Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm) + t.translation_mm;
  return Point3{static_cast<float>(v(0)), static_cast<float>(v(1)), static_cast<float>(v(2))};
}

Point3 random_point(Rng& rng) {
  return Point3{static_cast<float>(rng.uniform(-3500.0, 3500.0)),
                static_cast<float>(rng.uniform(-3500.0, 3500.0)),
                static_cast<float>(rng.uniform(0.0, 2000.0))};
}

RigidTransform robot_in_node() {
  Pose6 p;
  p.x_mm = -850.0;
  p.y_mm = 610.0;
  p.yaw_rad = deg_to_rad(70.0);
  return transform_from_pose6(p);
}

// Scene points 0..n-1 map to model points 0..n-1 under `t` with noise; the
// remaining points of both sets are unrelated.
void make_point_sets(const RigidTransform& t, std::size_t inliers, double noise_mm, Rng& rng) {
  for (std::size_t i = 0; i < kPoints; ++i) {
    g_a[i] = random_point(rng);
    if (i < inliers) {
      g_b[i] = apply(t, g_a[i]);
      g_b[i].x_mm += static_cast<float>(rng.normal(0.0, noise_mm));
      g_b[i].y_mm += static_cast<float>(rng.normal(0.0, noise_mm));
      g_b[i].z_mm += static_cast<float>(rng.normal(0.0, noise_mm));
    } else {
      g_b[i] = random_point(rng);
    }
  }
}

Status run_matcher(const RecognitionConfig& config = RecognitionConfig()) {
  return g_matcher.match(Span<const Point3>(g_a, kPoints), Span<const Point3>(g_b, kPoints),
                         g_candidates.span(), config, g_kept);
}

bool kept_contains(std::size_t candidate) {
  for (std::uint16_t k : g_kept) {
    if (k == candidate) return true;
  }
  return false;
}

bool kept_is_one_to_one() {
  for (std::size_t i = 0; i < g_kept.size(); ++i) {
    for (std::size_t j = i + 1; j < g_kept.size(); ++j) {
      const Correspondence& p = g_candidates[g_kept[i]];
      const Correspondence& q = g_candidates[g_kept[j]];
      if (p.a == q.a || p.b == q.b) return false;
    }
  }
  return true;
}

}  // namespace

TEST_GROUP(SpectralMatching){void setup() override{g_candidates.clear();
g_kept.clear();
}
}
;

TEST(SpectralMatching, KeepsInliersAndRejectsOutliers) {
  // 40 true correspondences (10 mm noise) and 60 random ones (60 % outliers),
  // shuffled; outliers reuse scene and model points of the inliers too.
  Rng rng(21);
  make_point_sets(robot_in_node(), 40, 10.0, rng);
  for (std::uint16_t i = 0; i < 40; ++i) (void)g_candidates.push_back(Correspondence{i, i, 0.9f});
  for (int k = 0; k < 60; ++k) {
    const std::uint16_t a = static_cast<std::uint16_t>(rng.below(kPoints));
    std::uint16_t b = static_cast<std::uint16_t>(rng.below(kPoints));
    if (b == a) b = static_cast<std::uint16_t>((b + 1) % kPoints);
    (void)g_candidates.push_back(Correspondence{a, b, static_cast<float>(rng.uniform(0.5, 1.0))});
  }
  for (std::size_t i = g_candidates.size() - 1; i > 0; --i) {  // Fisher-Yates
    const std::size_t j = rng.below(static_cast<std::uint32_t>(i + 1));
    const Correspondence t = g_candidates[i];
    g_candidates[i] = g_candidates[j];
    g_candidates[j] = t;
  }
  test::HeapGuard guard;
  CHECK(run_matcher() == Status::kOk);
  LONGS_EQUAL(0, guard.stop());
  std::size_t inliers = 0, outliers = 0;
  for (std::uint16_t k : g_kept) {
    const Correspondence& c = g_candidates[k];
    if (c.a == c.b && c.a < 40) {
      ++inliers;
    } else {
      ++outliers;
    }
  }
  CHECK_TEXT(inliers >= 36, "at least 90 % of the inliers are kept");
  CHECK_TEXT(outliers <= 2, "at most two outliers survive");
  CHECK(kept_is_one_to_one());
}

TEST(SpectralMatching, ConflictingCandidatesAreNeverBothKept) {
  // Model points 40 and 41 sit 5 mm apart at the true image of scene point 0, so
  // (0 -> 40) and (0 -> 41) are both geometrically right but share scene point 0;
  // (1 -> 42) and (2 -> 42) share model point 42, placed at the image of scene point 1.
  Rng rng(22);
  const RigidTransform t = robot_in_node();
  make_point_sets(t, 30, 5.0, rng);
  g_b[40] = apply(t, g_a[0]);
  g_b[41] = g_b[40];
  g_b[41].x_mm += 5.0f;
  g_b[42] = apply(t, g_a[1]);
  for (std::uint16_t i = 3; i < 30; ++i) (void)g_candidates.push_back(Correspondence{i, i, 0.9f});
  const std::size_t first = g_candidates.size();
  (void)g_candidates.push_back(Correspondence{0, 40, 0.9f});
  (void)g_candidates.push_back(Correspondence{0, 41, 0.9f});
  (void)g_candidates.push_back(Correspondence{1, 42, 0.9f});
  (void)g_candidates.push_back(Correspondence{2, 42, 0.9f});
  CHECK(run_matcher() == Status::kOk);
  CHECK(kept_is_one_to_one());
  CHECK(kept_contains(first) != kept_contains(first + 1));  // exactly one of the scene-point-0 pair
  CHECK(kept_contains(first + 2));                          // 1 -> 42 is right, 2 -> 42 is not
  CHECK_FALSE(kept_contains(first + 3));
}

TEST(SpectralMatching, LargerConsistentGroupWinsOverASmallerOne) {
  // Two identical-looking objects: 12 scene points of a chair match both the
  // chair where it is (group 1, consistent with 20 other points) and a second
  // chair elsewhere (group 2, a different transform). Every scene point may be
  // used once, so the group that agrees with the rest of the scene must win.
  Rng rng(23);
  const RigidTransform t = robot_in_node();
  make_point_sets(t, 32, 5.0, rng);
  RigidTransform elsewhere = t;
  elsewhere.translation_mm += Eigen::Vector3d(2500.0, -1800.0, 0.0);
  for (std::uint16_t i = 0; i < 12; ++i) g_b[100 + i] = apply(elsewhere, g_a[20 + i]);
  for (std::uint16_t i = 0; i < 32; ++i) (void)g_candidates.push_back(Correspondence{i, i, 0.9f});
  for (std::uint16_t i = 0; i < 12; ++i) {
    (void)g_candidates.push_back(
        Correspondence{static_cast<std::uint16_t>(20 + i), static_cast<std::uint16_t>(100 + i), 0.9f});
  }
  CHECK(run_matcher() == Status::kOk);
  std::size_t group1 = 0, group2 = 0;
  for (std::uint16_t k : g_kept) (k < 32 ? group1 : group2) += 1;
  CHECK(group1 >= 30);
  LONGS_EQUAL(0, group2);
}

TEST(SpectralMatching, TooManyCandidatesExceedCapacity) {
  for (std::size_t i = 0; i <= kMaxCorrespondences; ++i) {
    (void)g_candidates.push_back(Correspondence{static_cast<std::uint16_t>(i % kPoints),
                                                static_cast<std::uint16_t>(i / kPoints), 1.0f});
  }
  LONGS_EQUAL(kMaxCorrespondences + 1, g_candidates.size());
  CHECK(run_matcher() == Status::kCapacityExceeded);
  CHECK(g_kept.empty());
}

TEST(SpectralMatching, BadInputsAreErrors) {
  Rng rng(24);
  make_point_sets(robot_in_node(), 10, 0.0, rng);
  CHECK(run_matcher() == Status::kEmptyInput);
  (void)g_candidates.push_back(Correspondence{0, 0, 1.0f});
  (void)g_candidates.push_back(Correspondence{1, static_cast<std::uint16_t>(kPoints), 1.0f});
  CHECK(run_matcher() == Status::kOutOfRange);
  g_candidates[1].b = 1;
  g_a[1].x_mm = std::numeric_limits<float>::quiet_NaN();
  CHECK(run_matcher() == Status::kNonFiniteInput);
  g_a[1].x_mm = 0.0f;
  g_candidates[1].score = 0.0f;
  CHECK(run_matcher() == Status::kInvalidArgument);
  g_candidates[1].score = 1.0f;
  RecognitionConfig bad;
  bad.pair_sigma_mm = 0.0f;
  CHECK(run_matcher(bad) == Status::kInvalidArgument);
}
