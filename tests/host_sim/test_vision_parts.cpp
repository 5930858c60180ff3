// The vision tool's parts (tools/vision): OpenCV XML matrix reading, homography fit and RANSAC on
// correspondences with a known answer, ratio-test matching, GT disparity scoring, the JSON writer
// and the command-line parser. Fast: no picture is decoded except the GT in one test.
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "cli_args.h"
#include "disparity_eval.h"
#include "homography.h"
#include "json_writer.h"
#include "matching.h"
#include "opencv_xml.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc::vision;

namespace {

bool contains(const std::string& s, const char* part) {
  return s.find(part) != std::string::npos;
}

std::string xml(const std::string& rows, const std::string& data) {
  return "<?xml version=\"1.0\"?>\n<opencv_storage>\n<H type_id=\"opencv-matrix\">\n  <rows>" + rows +
         "</rows>\n  <cols>3</cols>\n  <dt>d</dt>\n  <data>" + data + "</data></H>\n</opencv_storage>\n";
}

// A fixed pseudo-random stream for the synthetic correspondences.
double uniform(std::uint64_t* s) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return static_cast<double>(*s >> 11) * (1.0 / 9007199254740992.0);
}

const Matrix3 kTrueH = {0.9, -0.2, 40.0, 0.15, 1.1, -12.0, 2e-4, -1e-4, 1.0};

}  // namespace

TEST_GROUP(VisionXml){};

TEST(VisionXml, ReadsTheGroundTruthHomographyOfGraf) {
  Matrix3 h{};
  std::string error;
  CHECK_TEXT(read_opencv_matrix3(HYBRIDLOC_SHARED_DATA_DIR "/images/H1to3p.xml", "H13", &h, &error),
             error.c_str());
  DOUBLES_EQUAL(7.6285898e-01, h[0], 1e-12);
  DOUBLES_EQUAL(2.2567123e+02, h[2], 1e-9);
  DOUBLES_EQUAL(-1.4364524e-05, h[7], 1e-15);
  DOUBLES_EQUAL(1.0, h[8], 0.0);
  // Without a node name: the first matrix of the file.
  Matrix3 first{};
  CHECK(read_opencv_matrix3(HYBRIDLOC_SHARED_DATA_DIR "/images/H1to3p.xml", "", &first, &error));
  CHECK(first == h);
}

TEST(VisionXml, RefusesWhatIsNotAThreeByThreeMatrix) {
  Matrix3 h{};
  std::string error;
  CHECK(!parse_opencv_matrix3(xml("2", "1 2 3 4 5 6"), "H", &h, &error));
  CHECK_TEXT(contains(error, "2 x 3, not 3 x 3"), error.c_str());
  CHECK(!parse_opencv_matrix3(xml("3", "1 2 3 4 5 6 7 8"), "H", &h, &error));
  CHECK_TEXT(contains(error, "8 numbers, not 9"), error.c_str());
  CHECK(!parse_opencv_matrix3(xml("3", "1 2 3 4 5 6 7 8 9 10"), "H", &h, &error));
  CHECK_TEXT(contains(error, "more than 9"), error.c_str());
  CHECK(!parse_opencv_matrix3(xml("3", "1 2 3 4 x 6 7 8 9"), "H", &h, &error));
  CHECK_TEXT(contains(error, "'x' is not a finite number"), error.c_str());
  CHECK(!parse_opencv_matrix3(xml("3", "1 2 3 4 5 6 7 8 9"), "H13", &h, &error));
  CHECK_TEXT(contains(error, "no node <H13>"), error.c_str());
  CHECK(!parse_opencv_matrix3("hello", "", &h, &error));
  CHECK_TEXT(contains(error, "not an OpenCV FileStorage"), error.c_str());
  CHECK(!read_opencv_matrix3("/nonexistent/h.xml", "", &h, &error));
  CHECK_TEXT(contains(error, "/nonexistent/h.xml: cannot be opened"), error.c_str());
  CHECK(parse_opencv_matrix3(xml("3", "1 0 0 0 1 0 0 0 1"), "H", &h, &error));
}

TEST_GROUP(VisionHomography){};

TEST(VisionHomography, FitRecoversAKnownHomographyFromExactPoints) {
  std::vector<Point2d> src, dst;
  std::vector<int> use;
  for (int i = 0; i < 12; ++i) {
    const Point2d p{30.0 + 37.0 * (i % 4), 20.0 + 51.0 * (i / 4)};
    Point2d q;
    CHECK(apply_homography(kTrueH, p, &q));
    src.push_back(p);
    dst.push_back(q);
    use.push_back(i);
  }
  Matrix3 h{};
  CHECK(fit_homography(src, dst, use, &h));
  for (std::size_t k = 0; k < 9; ++k) DOUBLES_EQUAL(kTrueH[k], h[k], 1e-6 * (1.0 + std::fabs(kTrueH[k])));
}

TEST(VisionHomography, RansacFindsTheInliersAmongOutliers) {
  std::uint64_t s = 42;
  std::vector<Point2d> src, dst;
  for (int i = 0; i < 60; ++i) {  // inliers with 0.5 px noise
    const Point2d p{400.0 * uniform(&s), 300.0 * uniform(&s)};
    Point2d q;
    CHECK(apply_homography(kTrueH, p, &q));
    q.x += uniform(&s) - 0.5;
    q.y += uniform(&s) - 0.5;
    src.push_back(p);
    dst.push_back(q);
  }
  for (int i = 0; i < 40; ++i) {  // outliers anywhere
    src.push_back(Point2d{400.0 * uniform(&s), 300.0 * uniform(&s)});
    dst.push_back(Point2d{500.0 * uniform(&s), 400.0 * uniform(&s)});
  }
  const RansacResult r = ransac_homography(src, dst, RansacParams{});
  CHECK(r.found);
  CHECK(r.inliers >= 60 && r.inliers <= 62);  // a random outlier may land within 3 px
  for (int i = 0; i < 60; ++i) CHECK(r.inlier[static_cast<std::size_t>(i)]);
  // The corners of a 400 x 300 object map where the true H puts them, within half a pixel.
  const Point2d corners[4] = {{0, 0}, {400, 0}, {400, 300}, {0, 300}};
  for (const Point2d& c : corners) {
    Point2d a, b;
    CHECK(apply_homography(r.h, c, &a));
    CHECK(apply_homography(kTrueH, c, &b));
    DOUBLES_EQUAL(b.x, a.x, 0.5);
    DOUBLES_EQUAL(b.y, a.y, 0.5);
  }
}

TEST(VisionHomography, TooFewOrCollinearPointsFindNothing) {
  std::vector<Point2d> src = {{0, 0}, {10, 0}, {0, 10}}, dst = src;
  CHECK(!ransac_homography(src, dst, RansacParams{}).found);
  src.clear();
  dst.clear();
  for (int i = 0; i < 20; ++i) {
    src.push_back(Point2d{static_cast<double>(i), 2.0 * i});
    dst.push_back(Point2d{static_cast<double>(i) + 5.0, 2.0 * i});
  }
  CHECK(!ransac_homography(src, dst, RansacParams{}).found);
}

TEST_GROUP(VisionMatching){};

TEST(VisionMatching, RatioTestKeepsDistinctNearestNeighbours) {
  // b: three 2-D descriptors; a[0] is next to b[1] only, a[1] halfway between b[0] and b[2].
  const std::vector<float> b = {0.0f, 0.0f, 1.0f, 1.0f, 2.0f, 0.0f};
  const std::vector<float> a = {1.05f, 0.95f, 1.0f, 0.0f};
  const std::vector<Match> m = ratio_matches(a, b, 2, 0.8);
  LONGS_EQUAL(1, m.size());
  LONGS_EQUAL(0, m[0].a);
  LONGS_EQUAL(1, m[0].b);
  DOUBLES_EQUAL(std::sqrt(0.05 * 0.05 * 2.0), m[0].distance, 1e-5);
  CHECK(ratio_matches(a, std::vector<float>(b.begin(), b.begin() + 2), 2, 0.8).empty());  // one candidate
}

TEST_GROUP(VisionDisparityScore){};

TEST(VisionDisparityScore, CountsOnlyKnownGroundTruth) {
  hybridloc::sim::Picture gt;
  gt.width_px = 4;
  gt.height_px = 2;
  gt.gray = {0, 10, 10, 10, 20, 20, 0, 20};
  const std::vector<DisparitySample> s = {{1.2, 0.1, 10.8},   // known 10, within 1
                                          {2.0, 0.0, 11.5},   // known 10, off by 1.5
                                          {0.0, 0.0, 5.0},    // unknown
                                          {0.6, 1.4, 19.0},   // (1, 1): 20, within
                                          {-3.0, 0.0, 1.0}};  // off the picture
  DisparityScore score;
  std::string error;
  CHECK(score_disparities(s, gt, 4, 2, 1.0, &score, &error));
  LONGS_EQUAL(5, score.samples);
  LONGS_EQUAL(3, score.known);
  LONGS_EQUAL(2, score.within);
  DOUBLES_EQUAL(2.0 / 3.0, score.within_rate, 1e-12);
  DOUBLES_EQUAL((0.8 + 1.5 + 1.0) / 3.0, score.mean_abs_error_px, 1e-6);
  CHECK(!score_disparities(s, gt, 5, 2, 1.0, &score, &error));
  CHECK_TEXT(contains(error, "ground truth is 4 x 2 px but the left image is 5 x 2 px"), error.c_str());
}

TEST_GROUP(VisionJson){};

TEST(VisionJson, WritesNestedValuesWithCommasAndEscapes) {
  std::ostringstream out;
  JsonWriter j(out);
  j.begin_object();
  j.key("a").value(1);
  j.key("b").begin_array().value(1.5).value(std::nan("")).value(true).end_array();
  j.key("s\"").value("x\\y\n");
  j.key("o").begin_object().end_object();
  j.key("n").null();
  j.end_object();
  STRCMP_EQUAL("{\"a\":1,\"b\":[1.5,null,true],\"s\\\"\":\"x\\\\y\\n\",\"o\":{},\"n\":null}\n",
               out.str().c_str());
}

TEST_GROUP(VisionArgs){};

TEST(VisionArgs, AcceptsDeclaredOptionsAndRefusesTheRest) {
  ParsedArgs a;
  std::string error;
  CHECK(parse_args({"x.png", "--json", "o.json", "--fast", "y.png"}, {"json"}, {"fast"}, &a, &error));
  LONGS_EQUAL(2, a.positional.size());
  STRCMP_EQUAL("o.json", a.get("json").c_str());
  CHECK(a.flags.count("fast") == 1);
  CHECK(!parse_args({"--jsn", "o"}, {"json"}, {}, &a, &error));
  STRCMP_EQUAL("unknown option --jsn", error.c_str());
  CHECK(!parse_args({"--json"}, {"json"}, {}, &a, &error));
  STRCMP_EQUAL("option --json needs a value", error.c_str());
  CHECK(!parse_args({"--json", "a", "--json", "b"}, {"json"}, {}, &a, &error));
  STRCMP_EQUAL("option --json given twice", error.c_str());
  double v = 0.0;
  CHECK(parse_number("ratio", "0.75", 0.0, 1.0, &v, &error));
  DOUBLES_EQUAL(0.75, v, 0.0);
  CHECK(!parse_number("ratio", "0.75x", 0.0, 1.0, &v, &error));
  CHECK(!parse_number("ratio", "nan", 0.0, 1.0, &v, &error));
  CHECK(!parse_number("ratio", "2", 0.0, 1.0, &v, &error));
  CHECK_TEXT(contains(error, "--ratio must be a number in"), error.c_str());
}
