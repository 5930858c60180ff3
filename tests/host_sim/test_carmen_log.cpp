// The CARMEN log reader: every message it reads, the beam geometry of the four
// supported beam counts, no-return readings, and malformed lines that must give
// an error naming their line, never a crash. Then the four real logs.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/carmen/log.h"
#include "hybridloc/carmen/scan_points.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::carmen;

namespace {

// A FLASER/RLASER line with n ranges all equal to `range_m` (or the given ranges).
std::string laser_line(const char* tag, const std::vector<double>& ranges, double t_s) {
  std::ostringstream o;
  o << tag << " " << ranges.size();
  for (double r : ranges) o << " " << r;
  o << " 1.5 -2.25 0.5 1.4 -2.2 0.45 " << t_s << " pippo " << t_s + 0.001;
  return o.str();
}

std::string laser_line(std::size_t n, double range_m, double t_s) {
  return laser_line("FLASER", std::vector<double>(n, range_m), t_s);
}

bool parse(const std::string& text, Log* log, ParseError* error) {
  std::istringstream in(text);
  return parse_log(in, "test.log", log, error);
}

// Parses `text`, expects an error on `line` whose message contains `fragment`.
void expect_error(const std::string& text, std::size_t line, const char* fragment) {
  Log log;
  ParseError e;
  CHECK_FALSE_TEXT(parse(text, &log, &e), text.substr(0, 60).c_str());
  LONGS_EQUAL(line, e.line);
  const std::string s = e.to_string();
  CHECK_TEXT(s.find("test.log:" + std::to_string(line) + ": ") == 0, s.c_str());
  CHECK_TEXT(s.find(fragment) != std::string::npos, s.c_str());
}

const std::string kHead =
    "# message formats defined: PARAM SYNC ODOM FLASER RLASER\n"
    "PARAM robot_front_laser_max 80.99 nohost 0\n";

}  // namespace

TEST_GROUP(CarmenLog){};

TEST(CarmenLog, ReadsParamsLasersOdometryCommentsAndSkipsOtherMessages) {
  const std::string text =
      kHead +
      "PARAM simulator_num_readings 181\n"
      "\n" +
      laser_line(180, 1.0, 10.0) + "\n" + laser_line(181, 2.0, 10.2) + "\n" +
      "ODOM 1.25 -0.5 0.75 0.3 -0.1 0.01 10.25 pippo 10.26\n" + laser_line(360, 3.0, 10.4) + "\r\n" +  // CRLF
      "NEFF 15\n" + laser_line(361, 4.0, 10.6) + "\n" +
      laser_line("RLASER", std::vector<double>(180, 5.0), 10.7) + "\n" + "   # indented comment\n";
  Log log;
  ParseError e;
  CHECK_TEXT(parse(text, &log, &e), e.to_string().c_str());
  LONGS_EQUAL(12, log.lines);
  LONGS_EQUAL(3, log.comment_lines);
  LONGS_EQUAL(2, log.params.size());
  STRCMP_EQUAL("80.99", log.param("robot_front_laser_max")->value.c_str());
  STRCMP_EQUAL("181", log.param("simulator_num_readings")->value.c_str());
  CHECK(log.param("absent") == nullptr);
  DOUBLES_EQUAL(80.99, declared_max_range_m(log), 1e-12);

  LONGS_EQUAL(4, log.scans.size());
  const std::size_t beams[] = {180, 181, 360, 361};
  for (std::size_t i = 0; i < 4; ++i) {
    LONGS_EQUAL(beams[i], log.scans[i].ranges_m.size());
    DOUBLES_EQUAL(1.0 + static_cast<double>(i), log.scans[i].ranges_m.back(), 1e-6);
  }
  const LaserScan& s = log.scans[1];
  LONGS_EQUAL(6, s.line);
  DOUBLES_EQUAL(1.5, s.x_m, 1e-12);
  DOUBLES_EQUAL(-2.25, s.y_m, 1e-12);
  DOUBLES_EQUAL(0.5, s.theta_rad, 1e-12);
  DOUBLES_EQUAL(1.4, s.odom_x_m, 1e-12);
  DOUBLES_EQUAL(0.45, s.odom_theta_rad, 1e-12);
  DOUBLES_EQUAL(10.2, s.ipc_timestamp_s, 1e-9);
  STRCMP_EQUAL("pippo", s.host.c_str());
  DOUBLES_EQUAL(10.201, s.logger_timestamp_s, 1e-9);

  LONGS_EQUAL(1, log.rear_scans.size());
  LONGS_EQUAL(1, log.odometry.size());
  const Odometry& o = log.odometry[0];
  DOUBLES_EQUAL(1.25, o.x_m, 1e-12);
  DOUBLES_EQUAL(-0.5, o.y_m, 1e-12);
  DOUBLES_EQUAL(0.75, o.theta_rad, 1e-12);
  DOUBLES_EQUAL(0.3, o.tv_m_s, 1e-12);
  DOUBLES_EQUAL(-0.1, o.rv_rad_s, 1e-12);
  DOUBLES_EQUAL(10.25, o.ipc_timestamp_s, 1e-12);
  LONGS_EQUAL(7, o.line);
  LONGS_EQUAL(1, log.skipped_messages.at("NEFF"));
}

TEST(CarmenLog, BeamAnglesFollowTheStepRuleOfEachBeamCount) {
  struct Case {
    std::size_t n;
    double step_deg;
    double last_deg;
  };
  const Case cases[] = {{180, 1.0, 89.0}, {181, 1.0, 90.0}, {360, 0.5, 89.5}, {361, 0.5, 90.0}};
  for (const Case& c : cases) {
    BeamGeometry g;
    CHECK(beam_geometry(c.n, &g));
    DOUBLES_EQUAL(-90.0, algo::rad_to_deg(g.start_rad), 1e-9);
    DOUBLES_EQUAL(c.step_deg, algo::rad_to_deg(g.step_rad), 1e-9);
    LaserScan scan;
    scan.ranges_m.assign(c.n, 2.0f);
    std::vector<algo::Point2> pts;
    scan_points_mm(scan, PointOptions{}, &pts);
    LONGS_EQUAL(c.n, pts.size());
    DOUBLES_EQUAL(0.0, pts.front().x_mm, 1e-3);  // first beam points right: (0, -2000)
    DOUBLES_EQUAL(-2000.0, pts.front().y_mm, 1e-3);
    const double a = algo::deg_to_rad(c.last_deg);  // last beam on the left
    DOUBLES_EQUAL(2000.0 * std::cos(a), pts.back().x_mm, 1e-2);
    DOUBLES_EQUAL(2000.0 * std::sin(a), pts.back().y_mm, 1e-2);
  }
  BeamGeometry g;
  CHECK_FALSE(beam_geometry(200, &g));
  CHECK_FALSE(beam_geometry(0, &g));
}

TEST(CarmenLog, DropsReadingsAtTheMaximumRangeAndNonPositiveOnes) {
  LaserScan scan;
  // Beam 90 of 181 points straight ahead.
  scan.ranges_m.assign(181, 81.91f);
  scan.ranges_m[0] = 81.83f;  // Intel's no-return value
  scan.ranges_m[1] = 0.0f;
  scan.ranges_m[2] = -1.0f;
  scan.ranges_m[90] = 25.5f;
  scan.ranges_m[91] = 49.95f;
  std::vector<algo::Point2> pts;
  scan_points_mm(scan, PointOptions{}, &pts);
  LONGS_EQUAL(2, pts.size());
  DOUBLES_EQUAL(25500.0, pts[0].x_mm, 1e-2);
  DOUBLES_EQUAL(0.0, pts[0].y_mm, 1e-2);
  pts.clear();
  scan_points_mm(scan, PointOptions{50.0, kDefaultNoReturnMarginM}, &pts);  // ACES: 50 m means no return
  LONGS_EQUAL(1, pts.size());
}

TEST(CarmenLog, MalformedLinesGiveTheirLineNumberAndWhatIsWrong) {
  // A beam count that does not match the ranges that follow.
  std::vector<double> r179(179, 1.0);
  std::string wrong = laser_line("FLASER", r179, 1.0);
  wrong.replace(7, 3, "180");
  expect_error(kHead + wrong + "\n", 3, "180 beams need 190 fields after the tag");
  // Too many ranges for the count.
  std::string extra = laser_line("FLASER", std::vector<double>(181, 1.0), 1.0);
  extra.replace(7, 3, "180");
  expect_error(kHead + extra + "\n", 3, "wrong beam count");
  // A range that is not a number.
  std::string bad = laser_line(180, 1.0, 1.0);
  bad.replace(bad.find(" 1 1 1") + 1, 1, "1.0x");
  expect_error(kHead + laser_line(180, 1.0, 0.5) + "\n" + bad + "\n", 4,
               "range 0 (field 2) is not a number: '1.0x'");
  // NaN and infinity are not accepted as numbers.
  std::string nan_line = laser_line(180, 1.0, 1.0);
  nan_line.replace(nan_line.find(" 1 1 1") + 3, 1, "nan");
  expect_error(kHead + nan_line + "\n", 3, "range 1 (field 3) is not a number: 'nan'");
  // Count not a number, unsupported count, missing count.
  expect_error(kHead + "FLASER abc 1 2 3\n", 3, "beam count 'abc' is not a whole number");
  expect_error(kHead + "FLASER -180 1 2 3\n", 3, "beam count '-180' is not a whole number");
  expect_error(kHead + laser_line(200, 1.0, 1.0) + "\n", 3, "unsupported beam count 200");
  expect_error(kHead + "FLASER\n", 3, "missing beam count");
  expect_error(kHead + "FLASER 5000 1 2 3\n", 3, "unsupported beam count 5000");
  expect_error(kHead + "FLASER 99999999999999999999\n", 3, "is not a whole number");
  // Truncated line: the last line of a file cut in the middle of its ranges.
  const std::string full = laser_line(361, 1.0, 1.0);
  expect_error(kHead + laser_line(180, 1.0, 0.5) + "\n" + full.substr(0, full.size() / 2), 4,
               "truncated line");
  // A bad time stamp, pose field or logger time stamp.
  std::string ts = laser_line(180, 1.0, 1.0);
  ts.replace(ts.find(" pippo"), 0, "s");
  expect_error(kHead + ts + "\n", 3, "ipc_timestamp (field 188) is not a number: '1s'");
  std::string pose = laser_line(180, 1.0, 1.0);
  pose.replace(pose.find(" -2.25 "), 7, " y ");
  expect_error(kHead + pose + "\n", 3, "y (field 183) is not a number: 'y'");
  // ODOM with missing fields, or a non-numeric one.
  expect_error(kHead + "ODOM 1 2 3 0 0\n", 3, "ODOM: expected 9 fields after the tag");
  expect_error(kHead + "ODOM 1 2 3 0 0 0 t pippo 1\n", 3,
               "ODOM: ipc_timestamp (field 7) is not a number: 't'");
  expect_error(kHead + "ODOM 1 2 3 0 0 0 1 pippo\n", 3, "found 8");
  // PARAM with the wrong number of fields or a bad timestamp.
  expect_error("PARAM robot_use_laser on nohost\n", 1,
               "PARAM: expected 'name value' or 'name value host timestamp'");
  expect_error("PARAM robot_use_laser\n", 1, "found 1 fields");
  expect_error("PARAM robot_use_laser on nohost zero\n", 1, "PARAM: timestamp (field 4) is not a number");
}

TEST(CarmenLog, StopsAtTheFirstBadLineKeepingWhatWasRead) {
  Log log;
  ParseError e;
  const std::string text =
      kHead + laser_line(180, 1.0, 1.0) + "\nODOM x\n" + laser_line(180, 1.0, 2.0) + "\n";
  CHECK_FALSE(parse(text, &log, &e));
  LONGS_EQUAL(4, e.line);
  LONGS_EQUAL(1, log.scans.size());
}

TEST(CarmenLog, AnEmptyInputIsAnEmptyLogAndAMissingFileAClearError) {
  Log log;
  ParseError e;
  CHECK(parse("", &log, &e));
  LONGS_EQUAL(0, log.scans.size());
  CHECK(parse("\n\n# only comments\n", &log, &e));
  LONGS_EQUAL(3, log.comment_lines);
  CHECK_FALSE(read_log("/nonexistent/dir/x.log", &log, &e));
  LONGS_EQUAL(0, e.line);
  CHECK_TEXT(e.to_string().find("/nonexistent/dir/x.log: cannot open: No such file or directory") !=
                 std::string::npos,
             e.to_string().c_str());
}

TEST(CarmenLog, GarbageBytesAreAnErrorNotACrash) {
  std::string junk = kHead;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>((i * 131 + 7) % 256);
  Log log;
  ParseError e;
  // Either an unknown message (skipped) or a malformed one (error): never a crash.
  if (!parse(junk, &log, &e)) CHECK(e.line >= 3);
  std::string lasers = kHead + "FLASER 180";
  for (int i = 0; i < 180; ++i) lasers += " \x01\xff";
  expect_error(lasers + "\n", 3, "FLASER");
}

TEST(CarmenLog, ReadsTheFourRealLogs) {
  struct Case {
    const char* file;
    std::size_t scans;
    std::size_t beams;
    double max_range_m;
  };
  const Case cases[] = {{"intel.gfs.log", 910, 180, 81.91},
                        {"aces-corrected.log.gz", 440, 180, 50.0},
                        {"seattle-corrected.log.gz", 241, 361, 81.91},
                        {"freiburg-101-corrected.log.gz", 292, 360, 80.99}};
  for (const Case& c : cases) {
    const std::string path = std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/laser/" + c.file;
    if (path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0 && !gzip_supported()) continue;
    Log log;
    ParseError e;
    CHECK_TEXT(read_log(path, &log, &e), e.to_string().c_str());
    LONGS_EQUAL(c.scans, log.scans.size());
    std::size_t returns = 0;
    const PointOptions po{c.max_range_m, kDefaultNoReturnMarginM};
    std::vector<algo::Point2> pts;
    for (const LaserScan& s : log.scans) {
      LONGS_EQUAL(c.beams, s.ranges_m.size());
      pts.clear();
      scan_points_mm(s, po, &pts);
      returns += pts.size();
      // No no-return reading is kept as a point.
      for (const algo::Point2& p : pts) CHECK(std::hypot(p.x_mm, p.y_mm) < 1000.0 * (c.max_range_m - 0.1));
    }
    CHECK(returns > log.scans.size() * c.beams / 2);
  }
}

TEST(CarmenLog, ARangeBeyondAnyLaserIsRefusedNotReadAsInfinity) {
  std::vector<double> ranges(180, 2.0);
  ranges[7] = 1e300;  // finite as a double, infinite as the float a range is kept in
  expect_error(laser_line("FLASER", ranges, 1.0), 1, "range 7 (field 9) is outside [-1e6, 1e6] m: '1e+300'");
}
