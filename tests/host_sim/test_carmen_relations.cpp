// Relations files (Kümmerle et al. 2009) and their matching to the scans of a log:
// parsing, malformed lines, the time offset and tolerance, and the Intel figures
// the issue names (127 relations matched, 16 on one scan, 111 pairs).
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/relations.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::carmen;

namespace {

constexpr double kIntelOffsetS = 976052857.337;

bool parse(const std::string& text, std::vector<Relation>* out, ParseError* e) {
  std::istringstream in(text);
  return parse_relations(in, "test.relations", out, e);
}

void expect_error(const std::string& text, std::size_t line, const char* fragment) {
  std::vector<Relation> r;
  ParseError e;
  CHECK_FALSE(parse(text, &r, &e));
  LONGS_EQUAL(line, e.line);
  const std::string s = e.to_string();
  CHECK_TEXT(s.find("test.relations:" + std::to_string(line) + ": ") == 0, s.c_str());
  CHECK_TEXT(s.find(fragment) != std::string::npos, s.c_str());
}

std::vector<LaserScan> scans_at(const std::vector<double>& times_s) {
  std::vector<LaserScan> scans(times_s.size());
  for (std::size_t i = 0; i < times_s.size(); ++i) scans[i].ipc_timestamp_s = times_s[i];
  return scans;
}

Relation relation(double t1, double t2) {
  Relation r;
  r.t1_s = t1;
  r.t2_s = t2;
  return r;
}

}  // namespace

TEST_GROUP(CarmenRelations){};

TEST(CarmenRelations, ParsesRelationsAndComments) {
  std::vector<Relation> r;
  ParseError e;
  CHECK(
      parse("# t1 t2 x y z roll pitch yaw\n"
            "976052905.167303 976052911.885496 -0.056990 -0.128430 0.000000 0.000000 0.000000 -1.682210\n"
            "\n"
            "1 2 0.5 0.25 0 0 0 3.5\r\n",
            &r, &e));
  LONGS_EQUAL(2, r.size());
  DOUBLES_EQUAL(976052905.167303, r[0].t1_s, 1e-6);
  DOUBLES_EQUAL(976052911.885496, r[0].t2_s, 1e-6);
  LONGS_EQUAL(2, r[0].line);
  const algo::Pose2 p = r[0].planar();
  DOUBLES_EQUAL(-56.990, p.x_mm, 1e-9);
  DOUBLES_EQUAL(-128.430, p.y_mm, 1e-9);
  DOUBLES_EQUAL(-1.682210, p.theta_rad, 1e-12);
  // Yaw is wrapped into (-pi, pi].
  DOUBLES_EQUAL(3.5 - 2.0 * algo::kPi, r[1].planar().theta_rad, 1e-12);
  LONGS_EQUAL(4, r[1].line);
}

TEST(CarmenRelations, MalformedLinesGiveTheirLineNumber) {
  const std::string good = "1 2 0.5 0.25 0 0 0 0.1\n";
  expect_error(good + "1 2 0.5 0.25 0 0 0\n", 2, "expected 8 fields (t1 t2 x y z roll pitch yaw), found 7");
  expect_error(good + good + "1 2 0.5 0.25 0 0 0 0.1 9\n", 3, "found 9");
  expect_error(good + "1 2 0.5 abc 0 0 0 0.1\n", 2, "y (field 4) is not a number: 'abc'");
  expect_error("1 2 0.5 0.25 0 0 0 inf\n", 1, "yaw (field 8) is not a number");
  expect_error("1 2 0.5 0.25 0 0", 1, "found 6");  // truncated last line
}

TEST(CarmenRelations, AnOffsetBeyondAMillionMetresIsRefusedNotTurnedIntoInfinity) {
  expect_error("# ok\n100 101 1e306 0 0 0 0 0\n", 2, "relation: x, y, z must be within [-1e6, 1e6] m");
  std::vector<Relation> r;
  ParseError e;
  CHECK_TRUE(parse("100 101 1e6 -1e6 0 0 0 0\n", &r, &e));  // the limit itself is read
}

TEST(CarmenRelations, MatchesEachEndToTheNearestScanWithinTheTolerance) {
  // Log times are relative; relations are absolute: offset 100 s.
  const std::vector<LaserScan> scans = scans_at({10.0, 10.5, 11.0, 10.5});
  const std::vector<Relation> relations = {
      relation(110.004, 110.497),  // scans 0 -> 1 (1 and 3 tie at 10.5: the earlier one)
      relation(111.0, 110.0),      // 2 -> 0
      relation(110.0, 110.004),    // both ends on scan 0: skipped
      relation(110.0, 110.25),     // t2 matches nothing
      relation(109.0, 111.0),      // t1 matches nothing
      relation(110.0, 110.5071),   // just beyond the tolerance
  };
  MatchOptions options;
  options.time_offset_s = 100.0;
  options.tolerance_s = 0.006;
  const MatchResult m = match_relations(scans, relations, options);
  LONGS_EQUAL(6, m.relations);
  LONGS_EQUAL(3, m.matched);
  LONGS_EQUAL(1, m.same_scan);
  LONGS_EQUAL(2, m.pairs.size());
  LONGS_EQUAL(0, m.pairs[0].relation);
  LONGS_EQUAL(0, m.pairs[0].reference_scan);
  LONGS_EQUAL(1, m.pairs[0].query_scan);
  LONGS_EQUAL(1, m.pairs[1].relation);
  LONGS_EQUAL(2, m.pairs[1].reference_scan);
  LONGS_EQUAL(0, m.pairs[1].query_scan);
  // Without the offset nothing matches.
  LONGS_EQUAL(0, match_relations(scans, relations, MatchOptions{}).matched);
  // An empty log or no relations: nothing, no crash.
  LONGS_EQUAL(0, match_relations({}, relations, options).matched);
  LONGS_EQUAL(0, match_relations(scans, {}, options).relations);
}

TEST(CarmenRelations, IntelMatches127RelationsOf16OnOneScanLeaving111Pairs) {
  const std::string dir = std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/laser/";
  Log log;
  std::vector<Relation> relations;
  ParseError e;
  CHECK_TEXT(read_log(dir + "intel.gfs.log", &log, &e), e.to_string().c_str());
  CHECK_TEXT(read_relations(dir + "intel.relations", &relations, &e), e.to_string().c_str());
  LONGS_EQUAL(910, log.scans.size());
  LONGS_EQUAL(2984, relations.size());
  MatchOptions options;
  options.time_offset_s = kIntelOffsetS;
  options.tolerance_s = 0.006;
  const MatchResult m = match_relations(log.scans, relations, options);
  LONGS_EQUAL(127, m.matched);
  LONGS_EQUAL(16, m.same_scan);
  LONGS_EQUAL(111, m.pairs.size());
  // The truth is "t2 in the frame of t1" (metres, radians): it agrees with the log's own
  // GMapping-corrected poses within 100 mm and 2° on most pairs (the inverse or a
  // flipped yaw would not: these relations turn by about 30°), within 400 mm and 15° on all.
  std::size_t close = 0;
  for (const ScanPair& p : m.pairs) {
    const algo::Pose2 rel = log_relative_pose(log.scans, p);
    const double dt_mm = std::hypot(rel.x_mm - p.truth.x_mm, rel.y_mm - p.truth.y_mm);
    const double dr_deg =
        algo::rad_to_deg(std::fabs(algo::wrap_angle_rad(rel.theta_rad - p.truth.theta_rad)));
    CHECK(dt_mm < 400.0);
    CHECK(dr_deg < 15.0);
    if (dt_mm < 100.0 && dr_deg < 2.0) ++close;
  }
  CHECK(close >= 95);  // 98 of 111 measured
}
