// The recording file (mapping/src/recording_file.cpp, docs/recording-format.md): a recording reads back
// bit-exactly (floats, doubles and the radians behind the degrees), every kind of malformed line is
// reported as "line N: message", edited texts never crash the reader, and files round-trip through a
// scratch directory with the path in every file error.
#include "hybridloc/mapping/recording_file.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;

namespace {

// A char array, not a std::string: CppUTest's leak check sees a global string's heap as a leak.
char g_dir[64];

template <typename T>
bool same_bits(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The first field in which a and b differ, bit for bit; empty when they are the same.
std::string first_difference(const Recording& a, const Recording& b) {
  if (a.source != b.source) return "source";
  if (!same_bits(a.origin.x_mm, b.origin.x_mm) || !same_bits(a.origin.y_mm, b.origin.y_mm) ||
      !same_bits(a.origin.theta_rad, b.origin.theta_rad)) {
    return "origin";
  }
  if (a.scans.size() != b.scans.size()) return "scan count";
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    const RecordedScan &sa = a.scans[i], &sb = b.scans[i];
    const std::string what = "scan " + std::to_string(i);
    if (!same_bits(sa.odometry.x_mm, sb.odometry.x_mm) || !same_bits(sa.odometry.y_mm, sb.odometry.y_mm) ||
        !same_bits(sa.odometry.theta_rad, sb.odometry.theta_rad)) {
      return what + " odometry";
    }
    if (sa.points_mm.size() != sb.points_mm.size()) return what + " point count";
    for (std::size_t k = 0; k < sa.points_mm.size(); ++k) {
      if (!same_bits(sa.points_mm[k].x_mm, sb.points_mm[k].x_mm) ||
          !same_bits(sa.points_mm[k].y_mm, sb.points_mm[k].y_mm)) {
        return what + " point " + std::to_string(k);
      }
    }
  }
  if (a.nodes.size() != b.nodes.size()) return "node count";
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const RecordedNode &na = a.nodes[i], &nb = b.nodes[i];
    const std::string what = "node " + std::to_string(i);
    if (na.name != nb.name || na.scan != nb.scan) return what;
    if (na.region_mm.size() != nb.region_mm.size()) return what + " region size";
    for (std::size_t v = 0; v < na.region_mm.size(); ++v) {
      if (!same_bits(na.region_mm[v].x_mm, nb.region_mm[v].x_mm) ||
          !same_bits(na.region_mm[v].y_mm, nb.region_mm[v].y_mm)) {
        return what + " region vertex " + std::to_string(v);
      }
    }
    if (na.views.size() != nb.views.size()) return what + " view count";
    for (std::size_t v = 0; v < na.views.size(); ++v) {
      if (!same_bits(na.views[v].pan_rad, nb.views[v].pan_rad) ||
          !same_bits(na.views[v].tilt_rad, nb.views[v].tilt_rad) || na.views[v].scan != nb.views[v].scan) {
        return what + " view " + std::to_string(v);
      }
    }
    if (na.features.size() != nb.features.size()) return what + " feature count";
    for (std::size_t k = 0; k < na.features.size(); ++k) {
      const RecordedFeature &fa = na.features[k], &fb = nb.features[k];
      const std::string feature = what + " feature " + std::to_string(k);
      if (fa.view != fb.view || fa.label != fb.label || !same_bits(fa.strength, fb.strength)) return feature;
      const algo::Point3 &pa = fa.feature.position_mm, &pb = fb.feature.position_mm;
      if (!same_bits(pa.x_mm, pb.x_mm) || !same_bits(pa.y_mm, pb.y_mm) || !same_bits(pa.z_mm, pb.z_mm)) {
        return feature + " position";
      }
      for (std::size_t d = 0; d < algo::kDescriptorDim; ++d) {
        if (!same_bits(fa.feature.descriptor.v[d], fb.feature.descriptor.v[d])) {
          return feature + " d" + std::to_string(d + 1);
        }
      }
    }
  }
  return std::string();
}

// Floats that need all their digits: odd fractions, the extremes, a subnormal, a negative zero.
float awkward_float(std::size_t i) {
  const float values[] = {1.0f / 3.0f, -2.0f / 7.0f, FLT_MAX,     -FLT_MIN, FLT_TRUE_MIN,
                          -0.0f,       0.1f,         16777217.0f, 1e-30f,   -1234.5678f};
  return values[i % (sizeof values / sizeof values[0])] * (i < 10 ? 1.0f : 0.5f);
}

RecordedFeature feature(std::size_t view, float strength, const char* label, std::size_t seed) {
  RecordedFeature f;
  f.view = view;
  f.strength = strength;
  f.label = label;
  f.feature.position_mm = algo::Point3{awkward_float(seed), -123.456f, 1500.0f / 7.0f};
  for (std::size_t d = 0; d < algo::kDescriptorDim; ++d) f.feature.descriptor.v[d] = awkward_float(seed + d);
  return f;
}

// 2 scans, 2 nodes (the second standing at the first scan), views (one of them taken at a station, the
// first scan) and features with and without labels.
Recording small_recording() {
  Recording r;
  r.source = "home  (rendered camera)";
  r.origin = algo::Pose2{7800.25, -1.0 / 7.0, 3.0};
  RecordedScan s0;
  s0.odometry = algo::Pose2{0.1, -1.0 / 3.0, 2.0 / 3.0};
  for (std::size_t k = 0; k < 12; ++k)
    s0.points_mm.push_back(algo::Point2{awkward_float(k), awkward_float(k + 3)});
  RecordedScan s1;
  s1.odometry = algo::Pose2{1234.5678901234567, 5e-324, -algo::kPi};
  s1.points_mm.push_back(algo::Point2{-0.0f, 4000.25f});
  r.scans = {s0, s1};

  RecordedNode a;
  a.name = "kitchen";
  a.scan = 1;
  a.views = {RecordedView{0.0, -0.0}, RecordedView{algo::deg_to_rad(45.0), 0.3}, RecordedView{-1.1, 0.2, 0}};
  a.features = {feature(0, 12.5f, "chair-2", 0), feature(2, 0.0f, "", 5), feature(1, 1.0f / 3.0f, "A", 9)};
  a.region_mm = {algo::Point2{awkward_float(1), 0.0f}, algo::Point2{5000.5f, -0.0f},
                 algo::Point2{4000.0f, 1.0f / 3.0f}};
  RecordedNode b;
  b.name = "hall_15_bytes__";
  b.scan = 0;
  b.views = {RecordedView{algo::kPi, -algo::kPi / 2}};
  b.features = {feature(0, 3.0f, "", 2)};
  r.nodes = {a, b};
  return r;
}

std::string parse_error(const std::string& text) {
  Recording r;
  std::string error;
  if (parse_recording(text, &r, &error)) return "(parsed)";
  return error;
}

const char* const kHeader = "hybridloc-recording 1\n";

std::string descriptor_text(std::size_t count) {
  std::string s;
  for (std::size_t d = 0; d < count; ++d) s += " 0.5";
  return s;
}

// A feature line on view 0 with a valid descriptor.
std::string feature_line(const std::string& label) {
  return "feature 0 1 " + label + " 1 2 3" + descriptor_text(algo::kDescriptorDim) + "\n";
}

}  // namespace

// clang-format off
TEST_GROUP(RecordingFile) {
  void setup() override {
    std::snprintf(g_dir, sizeof g_dir, "/tmp/hybridloc-recording-XXXXXX");
    CHECK(mkdtemp(g_dir) != nullptr);
  }
  void teardown() override {
    const char* names[] = {"a.recording", "bad.recording"};
    for (const char* n : names) ::unlink((std::string(g_dir) + "/" + n).c_str());
    ::rmdir((std::string(g_dir) + "/sub").c_str());
    ::rmdir(g_dir);
  }
};
// clang-format on

TEST(RecordingFile, RoundTripIsBitExact) {
  const Recording r = small_recording();
  const std::string text = format_recording(r);
  Recording back;
  std::string error;
  CHECK_TEXT(parse_recording(text, &back, &error), error.c_str());
  STRCMP_EQUAL("", error.c_str());
  STRCMP_EQUAL("", first_difference(r, back).c_str());
  STRCMP_EQUAL(text.c_str(), format_recording(back).c_str());
  // Labels: '-' in the file for an unlabelled feature; the node after its scan (node 'kitchen' stands at
  // scan 1, so both scans come first).
  CHECK(text.find(" - ") != std::string::npos);
  CHECK(text.find("chair-2") != std::string::npos);
  CHECK(text.rfind("scan ") < text.find("node kitchen 1"));
  // A view taken at a station names its scan; a view at the node point does not.
  const std::size_t station_view = text.find("\nview -63.");
  CHECK(station_view != std::string::npos);
  const std::string line =
      text.substr(station_view + 1, text.find('\n', station_view + 1) - station_view - 1);
  STRCMP_EQUAL(" 0", line.substr(line.size() - 2).c_str());
  LONGS_EQUAL(3, std::count(line.begin(), line.end(), ' '));
  CHECK(text.find("\nview 0 -0\n") != std::string::npos);
  // Read: no SCAN_INDEX is the node's scan.
  CHECK_TEXT(
      parse_recording(std::string(kHeader) + "scan 0 0 0 0\nscan 0 0 0 0\nnode a 1\nview 0 0\nview 9 0 0\n",
                      &back, &error),
      error.c_str());
  CHECK(back.nodes[0].views[0].scan == RecordedView::kAtNodePoint);
  LONGS_EQUAL(1, scan_of(back.nodes[0], back.nodes[0].views[0]));
  LONGS_EQUAL(0, back.nodes[0].views[1].scan);
}

TEST(RecordingFile, EveryAngleComesBackExactly) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Recording r;
  r.scans.resize(1);
  RecordedNode n;
  n.name = "n";
  for (int i = 0; i < 20000; ++i) {
    const double scale = std::pow(10.0, static_cast<double>(i % 9) - 4.0);  // 1e-4 .. 1e4 rad
    n.views.push_back(RecordedView{unit(rng) * scale, unit(rng) * algo::kPi});
  }
  n.views.push_back(RecordedView{1e300, -1e-300});
  r.nodes.push_back(n);
  Recording back;
  std::string error;
  CHECK_TEXT(parse_recording(format_recording(r), &back, &error), error.c_str());
  STRCMP_EQUAL("", first_difference(r, back).c_str());
}

TEST(RecordingFile, CommentsBlankLinesTabsAndCrlfAreIgnored) {
  const std::string text =
      "# a recording\r\n"
      "\r\n"
      "hybridloc-recording 1   # the header\r\n"
      "source   the home   world  \r\n"
      "scan\t10 20 90 2 1 2 3 4\r\n"
      "node a 0 # comment\n"
      "view 30 -15\n"
      "view 0 0\n" +
      feature_line("-") + "feature 1 2 tv 4 5 6" + descriptor_text(algo::kDescriptorDim);  // no last newline
  Recording r;
  std::string error;
  CHECK_TEXT(parse_recording(text, &r, &error), error.c_str());
  STRCMP_EQUAL("the home   world", r.source.c_str());
  LONGS_EQUAL(1, r.scans.size());
  CHECK(r.scans[0].odometry.x_mm == 10.0 && r.scans[0].odometry.y_mm == 20.0);
  DOUBLES_EQUAL(algo::kPi / 2, r.scans[0].odometry.theta_rad, 1e-15);
  LONGS_EQUAL(2, r.scans[0].points_mm.size());
  CHECK(r.scans[0].points_mm[1].x_mm == 3.0f && r.scans[0].points_mm[1].y_mm == 4.0f);
  LONGS_EQUAL(1, r.nodes.size());
  LONGS_EQUAL(2, r.nodes[0].views.size());
  DOUBLES_EQUAL(algo::deg_to_rad(30.0), r.nodes[0].views[0].pan_rad, 1e-15);
  DOUBLES_EQUAL(algo::deg_to_rad(-15.0), r.nodes[0].views[0].tilt_rad, 1e-15);
  LONGS_EQUAL(2, r.nodes[0].features.size());
  STRCMP_EQUAL("", r.nodes[0].features[0].label.c_str());
  STRCMP_EQUAL("tv", r.nodes[0].features[1].label.c_str());
  LONGS_EQUAL(1, r.nodes[0].features[1].view);
  CHECK(r.nodes[0].features[1].strength == 2.0f);
  CHECK(r.nodes[0].features[1].feature.position_mm.z_mm == 6.0f);
  CHECK(r.nodes[0].features[1].feature.descriptor.v[algo::kDescriptorDim - 1] == 0.5f);

  // An empty scan and a node with no views or features are fine.
  CHECK(parse_recording(std::string(kHeader) + "scan 0 0 0 0\nnode x 0\n", &r, &error));
  LONGS_EQUAL(0, r.scans[0].points_mm.size());
  LONGS_EQUAL(0, r.nodes[0].views.size());
}

TEST(RecordingFile, EachMalformedLineNamesItsLineAndProblem) {
  const std::string h = kHeader;
  const std::string scan = "scan 0 0 0 1 10 20\n";  // line 2 after the header
  const std::string node = "node a 0\n";
  const std::string view = "view 0 0\n";
  const std::string d = descriptor_text(algo::kDescriptorDim);
  struct Case {
    std::string text;
    const char* error;
  };
  const Case cases[] = {
      // The header.
      {"", "line 1: no 'hybridloc-recording 1' header (the text holds no records)"},
      {"# only\n\n# comments\n", "line 3: no 'hybridloc-recording 1' header (the text holds no records)"},
      {"scan 0 0 0 0\n", "line 1: the file must begin with the header 'hybridloc-recording 1', got 'scan'"},
      {"# c\n\nsource home\n",
       "line 3: the file must begin with the header 'hybridloc-recording 1', got 'source'"},
      {"hybridloc-recording 2\n", "line 1: version 2 is not supported (this reader reads version 1)"},
      {"hybridloc-recording one\n", "line 1: VERSION: 'one' is not a whole number"},
      {"hybridloc-recording\n", "line 1: 'hybridloc-recording' needs 1 value (VERSION), got 0"},
      {"hybridloc-recording 1 1\n", "line 1: 'hybridloc-recording' needs 1 value (VERSION), got 2"},
      {h + h, "line 2: second 'hybridloc-recording' header"},
      // Records and fields.
      {h + "bogus 1 2\n", "line 2: unknown record 'bogus'"},
      {h + "Scan 0 0 0 0\n", "line 2: unknown record 'Scan'"},
      {h + "source\n", "line 2: 'source' needs a text (what was mapped)"},
      {h + "source a\nsource b\n", "line 3: second 'source' record"},
      // The origin and regions.
      {h + "origin 1 2\n", "line 2: 'origin' needs 3 values (X_MM Y_MM THETA_DEG), got 2"},
      {h + "origin 1 2 3\norigin 1 2 3\n",
       "line 3: second 'origin' (the first node's pose in the map frame is given once)"},
      {h + "region 0 0 1 0 1 1\n", "line 2: 'region' before any 'node' (a region belongs to the last node)"},
      {h + scan + node + "region 0 0 1 0 1\n",
       "line 4: region: an odd number of coordinates (5); vertices are x y pairs"},
      {h + scan + node + "region 0 0 1 0\n", "line 4: region: 2 vertices; a region needs at least 3"},
      {h + scan + node + "region 0 0 1 0 1 1\nregion 0 0 1 0 1 1\n",
       "line 5: node 'a' has a second 'region'"},
      {h + scan + node + "region 0 0 1 x 1 1\n", "line 4: y2: 'x' is not a number"},
      {h + "source " + std::string(257, 's') + "\n",
       "line 2: the source text is 257 bytes long; it is at most 256 bytes"},
      {h + "scan 0 0 0 0\x01\n", "line 2: byte 0x01 at column 13 is not text"},
      {h + std::string("scan 0 0\0 0 0\n", 14), "line 2: byte 0x00 at column 9 is not text"},
      {h + "scan " + std::string(65, '1') + " 0 0 0\n",
       "line 2: field 2 is 65 bytes long; a field is at most 64 bytes"},
      // scan
      {h + "scan 1 2 3\n", "line 2: 'scan' needs X_MM Y_MM THETA_DEG N and N points (x y), got 3 values"},
      {h + "scan 0 0 0 2 1 2 3\n", "line 2: scan: N is 2, so 4 coordinates must follow, got 3"},
      {h + "scan 0 0 0 1 1 2 3\n", "line 2: scan: N is 1, so 2 coordinates must follow, got 3"},
      {h + "scan 0 0 0 0 5\n", "line 2: scan: N is 0, so 0 coordinates must follow, got 1"},
      {h + "scan 0 abc 0 0\n", "line 2: Y_MM: 'abc' is not a number"},
      {h + "scan 0 0 0 2 1 2 3 0x10\n", "line 2: y2: '0x10' is not a number"},
      {h + "scan 0 0 0 1 1,5 2\n", "line 2: x1: '1,5' is not a number"},
      {h + "scan 0 0 1e 0\n", "line 2: THETA_DEG: '1e' is not a number"},
      {h + "scan nan 0 0 0\n", "line 2: X_MM: 'nan' is not a finite number"},
      {h + "scan 0 0 -Inf 0\n", "line 2: THETA_DEG: '-Inf' is not a finite number"},
      {h + "scan 1e999 0 0 0\n", "line 2: X_MM: '1e999' is out of range"},
      {h + "scan 0 0 0 1 1e39 0\n", "line 2: x1: '1e39' is out of range for a float"},
      {h + "scan 0 0 0 -1\n", "line 2: N: '-1' is not a whole number"},
      {h + "scan 0 0 0 1.0 1 2\n", "line 2: N: '1.0' is not a whole number"},
      {h + "scan 0 0 0 99999999999999999999999\n",
       "line 2: scan has 99999999999999999999999 points; a scan holds at most 1440 (algo::kMaxScanPoints)"},
      // node
      {h + node, "line 2: node 'a': scan 0 does not exist yet (0 scans so far; a node comes after its scan)"},
      {h + scan + "node a 1\n",
       "line 3: node 'a': scan 1 does not exist yet (1 scan so far; a node comes after its scan)"},
      {h + scan + "node a\n", "line 3: 'node' needs 2 values (NAME SCAN_INDEX), got 1"},
      {h + scan + "node a 0 0\n", "line 3: 'node' needs 2 values (NAME SCAN_INDEX), got 3"},
      {h + scan + "node a x\n", "line 3: SCAN_INDEX: 'x' is not a whole number"},
      {h + scan + node + "\nnode a 0\n", "line 5: node name 'a' is used twice (first on line 3)"},
      {h + scan + "node abcdefghijklmnop 0\n",
       "line 3: node name 'abcdefghijklmnop' is 16 bytes long; a node name is at most 15 bytes"},
      // view
      {h + scan + view, "line 3: 'view' before any 'node' (a view belongs to the last node)"},
      {h + scan + node + "view 10\n",
       "line 4: 'view' needs 2 or 3 values (PAN_DEG TILT_DEG [SCAN_INDEX]), got 1"},
      {h + scan + node + "view 10 20 30 40\n",
       "line 4: 'view' needs 2 or 3 values (PAN_DEG TILT_DEG [SCAN_INDEX]), got 4"},
      {h + scan + node + "view 10 20 1\n",
       "line 4: view: scan 1 does not exist yet (1 scan so far; a node comes after the scans its views "
       "name)"},
      {h + scan + node + "view 10 20 -1\n", "line 4: SCAN_INDEX: '-1' is not a whole number"},
      {h + scan + node + "view 10 nan\n", "line 4: TILT_DEG: 'nan' is not a finite number"},
      // feature
      {h + scan + feature_line("-"),
       "line 3: 'feature' before any 'node' (a feature belongs to the last node)"},
      {h + scan + node + feature_line("-"),
       "line 4: feature: VIEW 0 is out of range: node 'a' has 0 views so far"},
      {h + scan + node + view + "feature 1 1 - 1 2 3" + d + "\n",
       "line 5: feature: VIEW 1 is out of range: node 'a' has 1 view so far"},
      {h + scan + node + view + "feature -1 1 - 1 2 3" + d + "\n",
       "line 5: VIEW: '-1' is not a whole number"},
      {h + scan + node + view + "feature 0 1 - 1 2 3" + descriptor_text(algo::kDescriptorDim - 1) + "\n",
       "line 5: 'feature' needs 42 values (VIEW STRENGTH LABEL X Y Z d1..d36), got 41"},
      {h + scan + node + view + "feature 0 1 - 1 2 3" + d + " 0.5\n",
       "line 5: 'feature' needs 42 values (VIEW STRENGTH LABEL X Y Z d1..d36), got 43"},
      {h + scan + node + view + feature_line("abcdefghijklmnop"),
       "line 5: LABEL: 'abcdefghijklmnop' is 16 bytes long; a label is at most 15 bytes"},
      {h + scan + node + view + "feature 0 inf - 1 2 3" + d + "\n",
       "line 5: STRENGTH: 'inf' is not a finite number"},
      {h + scan + node + view + "feature 0 1 - 1 y 3" + d + "\n", "line 5: Y: 'y' is not a number"},
      {h + scan + node + view + "feature 0 1 - 1 2 3" + descriptor_text(algo::kDescriptorDim - 1) + " x\n",
       "line 5: d36: 'x' is not a number"},
  };
  for (const Case& c : cases)
    STRCMP_EQUAL_TEXT(c.error, parse_error(c.text).c_str(), c.text.substr(0, 200).c_str());

  // The limits are where they say: 15-byte names and labels, algo::kMaxScanPoints points.
  STRCMP_EQUAL(
      "(parsed)",
      parse_error(h + scan + "node abcdefghijklmno 0\n" + view + feature_line("abcdefghijklmno")).c_str());
  std::string full = "scan 0 0 0 " + std::to_string(algo::kMaxScanPoints);
  for (std::size_t k = 0; k < algo::kMaxScanPoints; ++k) full += " 1 2";
  STRCMP_EQUAL("(parsed)", parse_error(h + full + "\n").c_str());
  std::string over = "scan 0 0 0 " + std::to_string(algo::kMaxScanPoints + 1);
  for (std::size_t k = 0; k <= algo::kMaxScanPoints; ++k) over += " 1 2";
  STRCMP_EQUAL("line 2: scan has 1441 points; a scan holds at most 1440 (algo::kMaxScanPoints)",
               parse_error(h + over + "\n").c_str());
  std::string region = "region";
  for (std::size_t k = 0; k < algo::kMaxRegionVertices; ++k) region += " " + std::to_string(k) + " 1";
  STRCMP_EQUAL("(parsed)", parse_error(h + scan + node + region + "\n").c_str());
  STRCMP_EQUAL("line 4: region: 65 vertices; a region holds at most 64 (algo::kMaxRegionVertices)",
               parse_error(h + scan + node + region + " 9 9\n").c_str());
}

TEST(RecordingFile, AFailedParseLeavesTheOutputAlone) {
  Recording r = small_recording();
  CHECK_FALSE(parse_recording(std::string(kHeader) + "scan 0 0 0 0\nbogus\n", &r, nullptr));
  STRCMP_EQUAL("", first_difference(small_recording(), r).c_str());
  std::string error;
  CHECK_FALSE(parse_recording(kHeader, nullptr, &error));
  CHECK(!error.empty());
}

// Random edits of a valid text (bytes changed, removed, doubled, lines cut): the reader either reads
// it or names a line, and what it reads formats to a text that reads back the same.
TEST(RecordingFile, EditedTextsNeverCrashTheReader) {
  const std::string base = format_recording(small_recording());
  std::mt19937 rng(7);
  const char alphabet[] = "0123456789 .-+eE#\n\t\rx-nodeviewfeaturescan";
  int parsed = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 5) {
        case 0:
          text[at] = alphabet[rng() % (sizeof alphabet - 1)];
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        case 2:
          text.insert(at, text.substr(at, 1 + rng() % 40));
          break;
        case 3:
          text[at] = static_cast<char>(rng() % 256);
          break;
        default:
          text.resize(at);
          break;
      }
    }
    Recording r;
    std::string error;
    if (parse_recording(text, &r, &error)) {
      ++parsed;
      Recording again;
      CHECK_TEXT(parse_recording(format_recording(r), &again, &error), error.c_str());
      STRCMP_EQUAL("", first_difference(r, again).c_str());
    } else {
      CHECK_TEXT(error.rfind("line ", 0) == 0, error.c_str());
      CHECK_TEXT(error.size() < 400, error.c_str());
    }
  }
  CHECK(parsed > 0);
}

TEST(RecordingFile, FilesRoundTripAndFileErrorsNameThePath) {
  const std::string path = std::string(g_dir) + "/a.recording";
  const Recording r = small_recording();
  std::string error;
  CHECK_TEXT(write_recording(path, r, &error), error.c_str());
  Recording back;
  CHECK_TEXT(load_recording(path, &back, &error), error.c_str());
  STRCMP_EQUAL("", first_difference(r, back).c_str());

  const std::string missing = std::string(g_dir) + "/none.recording";
  CHECK_FALSE(load_recording(missing, &back, &error));
  STRCMP_EQUAL((missing + ": cannot open: No such file or directory").c_str(), error.c_str());
  CHECK_FALSE(load_recording(g_dir, &back, &error));
  STRCMP_EQUAL((std::string(g_dir) + ": is a directory, not a recording file").c_str(), error.c_str());
  const std::string nowhere = std::string(g_dir) + "/sub/a.recording";
  CHECK_FALSE(write_recording(nowhere, r, &error));
  STRCMP_EQUAL((nowhere + ": cannot create: No such file or directory").c_str(), error.c_str());

  const std::string bad = std::string(g_dir) + "/bad.recording";
  {
    std::ofstream f(bad);
    f << kHeader << "scan 0 0 0 0\nnode a 3\n";
  }
  CHECK_FALSE(load_recording(bad, &back, &error));
  STRCMP_EQUAL(
      (bad + ": line 3: node 'a': scan 3 does not exist yet (1 scan so far; a node comes after its scan)")
          .c_str(),
      error.c_str());
  STRCMP_EQUAL("", first_difference(r, back).c_str());  // untouched by the failed loads
}

TEST(RecordingFile, WriteRefusesWhatWouldNotReadBack) {
  const std::string path = std::string(g_dir) + "/a.recording";
  struct Case {
    void (*spoil)(Recording*);
    const char* error;
  };
  const Case cases[] = {
      {[](Recording* r) { r->scans[0].points_mm[3].y_mm = std::numeric_limits<float>::infinity(); },
       "scan 0: point 3 is not finite"},
      {[](Recording* r) { r->scans[1].odometry.theta_rad = std::nan(""); },
       "scan 1: the odometry pose is not finite"},
      {[](Recording* r) { r->scans[1].points_mm.resize(algo::kMaxScanPoints + 1); },
       "scan 1: 1441 points; a scan holds at most 1440 (algo::kMaxScanPoints)"},
      {[](Recording* r) { r->nodes[1].name = "two words"; },
       "node 1: the name 'two words' is not 1 to 15 bytes without spaces, '#' or control bytes"},
      {[](Recording* r) { r->nodes[1].name = "kitchen"; }, "node 'kitchen': the name is used twice"},
      {[](Recording* r) { r->nodes[0].scan = 2; },
       "node 'kitchen': scan 2 is not in the recording (2 scans)"},
      {[](Recording* r) { r->nodes[0].views[1].tilt_rad = 1e307; },
       "node 'kitchen': view 1: the angles are not finite"},
      {[](Recording* r) { r->nodes[0].views[2].scan = 2; },
       "node 'kitchen': view 2: scan 2 is not in the recording (2 scans)"},
      {[](Recording* r) { r->nodes[0].features[2].view = 3; },
       "node 'kitchen': feature 2: view 3 is out of range (3 views)"},
      {[](Recording* r) { r->nodes[1].features[0].label = "-"; },
       "node 'hall_15_bytes__': feature 0: the label '-' is not 1 to 15 bytes without spaces, '#' or control "
       "bytes (and not '-', which reads back as unlabelled)"},
      {[](Recording* r) { r->nodes[1].features[0].feature.descriptor.v[7] = std::nanf(""); },
       "node 'hall_15_bytes__': feature 0: the strength, position or descriptor is not finite"},
      {[](Recording* r) { r->source = "home # kitchen"; },
       "the source text holds a '#' or a byte that is not text"},
      {[](Recording* r) { r->source = " home"; }, "the source text begins or ends with a space"},
  };
  for (const Case& c : cases) {
    Recording r = small_recording();
    c.spoil(&r);
    std::string error;
    CHECK_FALSE(write_recording(path, r, &error));
    STRCMP_EQUAL((path + ": " + c.error).c_str(), error.c_str());
  }
}
