#include <cmath>

#include "hybridloc/base/math.h"
#include "hybridloc/hal/scan_merger.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

constexpr double kHalfDegRad = kPi / 360.0;

LaserScan g_front;  // scans and merged scans are kilobytes: static storage
LaserScan g_back;
MergedScan g_merged;

// A 180° / 0.5° scan (361 beams, -90°..+90°) with every beam invalid.
void make_empty_361(LaserScan& s, std::uint64_t stamp_us) {
  s = LaserScan();
  s.stamp_us = stamp_us;
  s.first_angle_rad = -kPi / 2.0;
  s.step_rad = kHalfDegRad;
  s.count = 361;
  for (std::size_t i = 0; i < s.count; ++i) s.code[i] = BeamCode::kNoValue;
}

void set_beam(LaserScan& s, std::size_t i, std::uint32_t range_mm) {
  s.range_mm[i] = range_mm;
  s.code[i] = BeamCode::kValid;
}

const MergedPoint* find_point(std::uint8_t unit, std::uint16_t beam) {
  for (const MergedPoint& p : g_merged.points) {
    if (p.unit == unit && p.beam == beam) return &p;
  }
  return nullptr;
}

}  // namespace

TEST_GROUP(ScanMerger){void setup() override{make_empty_361(g_front, 1000000);
make_empty_361(g_back, 1010000);
}
}
;

TEST(ScanMerger, PlacesFrontAndBackBeamsInTheRobotFrame) {
  set_beam(g_front, 180, 1000);  // straight ahead of the front unit
  set_beam(g_front, 360, 500);   // +90°: to the robot's left
  set_beam(g_back, 180, 1000);   // straight ahead of the back unit = behind the robot
  set_beam(g_back, 360, 500);    // back unit's left = robot's right
  set_beam(g_back, 0, 700);      // back unit's right (-90°) = robot's left
  ScanMerger merger;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(5, g_merged.points.size());
  const MergedPoint* p = find_point(0, 180);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(1150.0, p->x_mm, 0.01);
  DOUBLES_EQUAL(0.0, p->y_mm, 0.01);
  p = find_point(0, 360);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(150.0, p->x_mm, 0.01);
  DOUBLES_EQUAL(500.0, p->y_mm, 0.01);
  p = find_point(1, 180);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(-1150.0, p->x_mm, 0.01);
  DOUBLES_EQUAL(0.0, p->y_mm, 0.01);
  p = find_point(1, 360);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(-150.0, p->x_mm, 0.01);
  DOUBLES_EQUAL(-500.0, p->y_mm, 0.01);
  p = find_point(1, 0);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(-150.0, p->x_mm, 0.01);
  DOUBLES_EQUAL(700.0, p->y_mm, 0.01);
}

TEST(ScanMerger, StampsWithTheLaterScan) {
  set_beam(g_front, 10, 2000);
  ScanMerger merger;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  CHECK(g_merged.stamp_us == 1010000u);
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.merge(g_back, g_front, &g_merged)));
  CHECK(g_merged.stamp_us == 1010000u);
  LONGS_EQUAL(2, merger.counters().merged);
}

TEST(ScanMerger, RefusesPairsTooFarApartInTime) {
  set_beam(g_front, 10, 2000);
  ScanMergerConfig config;
  config.max_skew_us = 5000;  // the scans are 10 ms apart
  ScanMerger merger(config);
  LONGS_EQUAL(static_cast<int>(Status::kOutOfRange),
              static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(0, g_merged.points.size());
  LONGS_EQUAL(1, merger.counters().skew_rejected);
  LONGS_EQUAL(0, merger.counters().merged);
}

TEST(ScanMerger, DropsInvalidAndOutOfRangeBeams) {
  set_beam(g_front, 0, 1000);
  set_beam(g_front, 1, 9000);  // beyond max_range_mm
  g_front.code[2] = BeamCode::kBeyondRange;
  ScanMerger merger;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(1, g_merged.points.size());
  LONGS_EQUAL(2 * 361 - 1, merger.counters().beams_dropped);
}

TEST(ScanMerger, TwoFullScansFitInTheMergedScan) {
  for (std::size_t i = 0; i < kLaserMaxBeams; ++i) {
    set_beam(g_front, i, 1000);
    set_beam(g_back, i, 1000);
  }
  g_front.count = g_back.count = kLaserMaxBeams;
  g_front.step_rad = g_back.step_rad = kPi / 400.0;
  ScanMerger merger;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(2 * kLaserMaxBeams, g_merged.points.size());
  // Every point lies on a 1 m circle around its unit.
  for (const MergedPoint& p : g_merged.points) {
    const double cx = p.unit == 0 ? 150.0 : -150.0;
    DOUBLES_EQUAL(1000.0, std::hypot(p.x_mm - cx, p.y_mm), 0.05);
  }
}

TEST(ScanMerger, RejectsMalformedScansAndMounts) {
  ScanMerger merger;
  g_front.count = kLaserMaxBeams + 1;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  make_empty_361(g_front, 1000000);
  g_front.step_rad = 0.0;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  make_empty_361(g_front, 1000000);
  g_front.first_angle_rad = std::nan("");
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(merger.merge(g_front, g_back, nullptr)));
  ScanMergerConfig bad;
  bad.mounts[1].theta_rad = std::nan("");
  ScanMerger bad_merger(bad);
  make_empty_361(g_front, 1000000);
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(bad_merger.merge(g_front, g_back, &g_merged)));
  LONGS_EQUAL(4, merger.counters().invalid_input);
}

TEST(ScanMerger, OneUnitAloneGivesItsHalfScanInTheRobotFrame) {
  set_beam(g_back, 180, 1000);  // behind the robot
  set_beam(g_back, 360, 500);   // the robot's right
  ScanMerger merger;
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(merger.single(g_back, 1, &g_merged)));
  LONGS_EQUAL(2, g_merged.points.size());
  const MergedPoint* p = find_point(1, 180);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(-1150.0, p->x_mm, 0.01);
  p = find_point(1, 360);
  CHECK(p != nullptr);
  DOUBLES_EQUAL(-500.0, p->y_mm, 0.01);
  CHECK(g_merged.stamp_us == g_back.stamp_us);
  LONGS_EQUAL(1, merger.counters().single);
  CHECK(merger.single(g_back, 2, &g_merged) == Status::kInvalidArgument);
  g_back.step_rad = 0.0;
  CHECK(merger.single(g_back, 1, &g_merged) == Status::kInvalidArgument);
  LONGS_EQUAL(2, merger.counters().invalid_input);
}

TEST(ScanMerger, TheRobotsTwoMountsAreTheDefault) {
  const ScanMergerConfig c;
  LONGS_EQUAL(2, c.count);
  DOUBLES_EQUAL(150.0, c.mounts[0].x_mm, 0.0);
  DOUBLES_EQUAL(0.0, c.mounts[0].theta_rad, 0.0);
  DOUBLES_EQUAL(-150.0, c.mounts[1].x_mm, 0.0);
  DOUBLES_EQUAL(kPi, c.mounts[1].theta_rad, 0.0);
}

TEST(ScanMerger, ThreeUnitsMergeInUnitOrder) {
  static LaserScan side;  // a third unit on the robot's left, looking left
  make_empty_361(side, 1020000);
  set_beam(side, 180, 1000);  // straight ahead of the side unit = the robot's left
  set_beam(g_back, 180, 1000);
  set_beam(g_front, 180, 1000);
  ScanMergerConfig c;
  c.count = 3;
  c.mounts[2] = LaserMount{0.0, 200.0, kPi / 2.0};
  ScanMerger merger(c);
  const LaserScan* scans[3] = {&g_front, &g_back, &side};
  LONGS_EQUAL(static_cast<int>(Status::kOk),
              static_cast<int>(merger.merge(Span<const LaserScan* const>(scans), &g_merged)));
  LONGS_EQUAL(3, g_merged.points.size());
  for (std::size_t i = 0; i < 3; ++i) LONGS_EQUAL(i, g_merged.points[i].unit);
  DOUBLES_EQUAL(0.0, g_merged.points[2].x_mm, 0.01);
  DOUBLES_EQUAL(1200.0, g_merged.points[2].y_mm, 0.01);
  CHECK(g_merged.stamp_us == side.stamp_us);  // the latest
  CHECK(merger.single(side, 2, &g_merged) == Status::kOk);
  // The earliest and the latest of the three decide the skew: 1000000 .. 1060000 is 60 ms.
  side.stamp_us = 1060000;
  CHECK(merger.merge(Span<const LaserScan* const>(scans), &g_merged) == Status::kOutOfRange);
  // As many scans as units, no fewer: two scans for three units are refused.
  CHECK(merger.merge(g_front, g_back, &g_merged) == Status::kInvalidArgument);
}

TEST(ScanMerger, UnitCountsOutsideTheCapacityAreRefused) {
  ScanMergerConfig c;
  c.count = 0;
  ScanMerger none(c);
  CHECK(none.merge(Span<const LaserScan* const>(), &g_merged) == Status::kInvalidArgument);
  c.count = static_cast<std::uint8_t>(kMaxLasers + 1);
  ScanMerger too_many(c);
  CHECK(too_many.merge(g_front, g_back, &g_merged) == Status::kInvalidArgument);
  CHECK(too_many.single(g_front, static_cast<std::uint8_t>(kMaxLasers), &g_merged) ==
        Status::kInvalidArgument);
}
