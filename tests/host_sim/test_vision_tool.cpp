// End to end: runs the built hybridloc-vision binary on the shared real data (box in a scene, the
// aloe stereo pair, graf 1 -> 3), on cases made here with known answers (a texture warped into a
// scene by a known homography, a stereo pair shifted by known disparities) and on bad input (a
// truncated PNG, a zero-size picture, a picture over capacity, a pair of different sizes, bad
// options): results read back from the JSON file, exit codes and messages checked.
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "homography.h"
#include "hybridloc/sim/picture_file.h"

#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using hybridloc::sim::Picture;
using hybridloc::vision::Matrix3;
using hybridloc::vision::Point2d;

namespace {

using Run = hybridloc::test::ToolRun;

Run run_vision(const std::string& args) {
#ifdef HYBRIDLOC_VISION_BINARY
  return hybridloc::test::run_tool(HYBRIDLOC_VISION_BINARY, args);
#else
  (void)args;
  FAIL("HYBRIDLOC_VISION_BINARY is not defined: the end-to-end test cannot find hybridloc-vision");
  return Run();
#endif
}

bool has(const Run& r, const char* text) {
  return r.output.find(text) != std::string::npos;
}

// A char array, not a std::string: CppUTest's leak check sees a global string's heap as a leak.
char g_dir[64];
const std::string kData = HYBRIDLOC_SHARED_DATA_DIR;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The numbers after "key": in a JSON text (a number, or the numbers of an array, flattened).
std::vector<double> numbers(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return out;
  std::size_t i = at + key.size() + 3;
  int depth = 0;
  do {
    const char c = json[i];
    if (c == '[') {
      ++depth;
      ++i;
    } else if (c == ']') {
      --depth;
      ++i;
    } else if (c == ',' || c == ' ') {
      ++i;
    } else {
      char* end = nullptr;
      const double v = std::strtod(json.c_str() + i, &end);
      if (end == json.c_str() + i) break;
      out.push_back(v);
      i = static_cast<std::size_t>(end - json.c_str());
    }
  } while (depth > 0 && i < json.size());
  return out;
}

double number(const std::string& json, const std::string& key) {
  const std::vector<double> v = numbers(json, key);
  return v.empty() ? std::nan("") : v[0];
}

Picture load(const std::string& path) {
  Picture p;
  std::string error;
  CHECK_TEXT(hybridloc::sim::read_picture(path, &p, &error), error.c_str());
  return p;
}

void save(const std::string& path, const Picture& p) {
  std::string error;
  CHECK_TEXT(hybridloc::sim::write_png(path, p, &error), error.c_str());
}

Picture blank(int w, int h, std::uint8_t v) {
  Picture p;
  p.width_px = w;
  p.height_px = h;
  p.gray.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), v);
  return p;
}

double bilinear(const Picture& p, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&p](int xx, int yy) {
    xx = xx < 0 ? 0 : (xx >= p.width_px ? p.width_px - 1 : xx);
    yy = yy < 0 ? 0 : (yy >= p.height_px ? p.height_px - 1 : yy);
    return static_cast<double>(p.at(xx, yy));
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

Matrix3 inverse(const Matrix3& m) {
  const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7], i = m[8];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  return Matrix3{(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
                 (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
                 (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
}

// The object warped by h over a background: scene(p) = object(h^-1 p) where that is inside.
Picture warp_into(const Picture& object, const Matrix3& h, const Picture& background) {
  Picture scene = background;
  const Matrix3 inv = inverse(h);
  for (int y = 0; y < scene.height_px; ++y) {
    for (int x = 0; x < scene.width_px; ++x) {
      Point2d q;
      if (!hybridloc::vision::apply_homography(inv, Point2d{static_cast<double>(x), static_cast<double>(y)},
                                               &q)) {
        continue;
      }
      if (q.x < 0.0 || q.y < 0.0 || q.x > object.width_px - 1 || q.y > object.height_px - 1) continue;
      scene.gray[static_cast<std::size_t>(y * scene.width_px + x)] =
          static_cast<std::uint8_t>(std::lround(bilinear(object, q.x, q.y)));
    }
  }
  return scene;
}

void write_h_xml(const std::string& path, const Matrix3& h) {
  std::ofstream f(path);
  f.precision(12);
  f << "<?xml version=\"1.0\"?>\n<opencv_storage>\n<H13 type_id=\"opencv-matrix\">\n  <rows>3</rows>\n  "
       "<cols>3</cols>\n  <dt>d</dt>\n  <data>\n";
  for (double v : h) f << " " << v;
  f << "</data></H13>\n</opencv_storage>\n";
}

}  // namespace

TEST_GROUP(VisionTool){void setup()
                           override{std::snprintf(g_dir, sizeof g_dir, "/tmp/hybridloc-vision-XXXXXX");
CHECK(mkdtemp(g_dir) != nullptr);
}
void teardown() override {
  const std::string cmd = "rm -rf '" + std::string(g_dir) + "'";
  CHECK(std::system(cmd.c_str()) == 0);
}
}
;

TEST(VisionTool, FindsTheBoxInTheSceneWhereOpenCvDoes) {
  const Run r = run_vision("find --object " + kData + "/images/box.png --scene " + kData +
                           "/images/box_in_scene.png --json " + std::string(g_dir) + "/box.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/box.json");
  CHECK_TEXT(j.find("\"found\":true") != std::string::npos, j.c_str());
  // Measured 74 inliers of 78 ratio-test (0.75) matches; OpenCV 4.6 SIFT gets 75 of 80.
  CHECK_TEXT(number(j, "inliers") >= 68, r.output.c_str());
  // The outline OpenCV 4.6 finds (SIFT, ratio 0.75, findHomography RANSAC 3 px, the corners
  // (0,0) (w,0) (w,h) (0,h) through perspectiveTransform), measured in a throwaway check:
  const double ref[8] = {118.84, 160.92, 284.71, 175.13, 267.98, 298.63, 89.45, 272.62};
  const std::vector<double> c = numbers(j, "corners");
  LONGS_EQUAL(8, c.size());
  for (int k = 0; k < 8; ++k)
    DOUBLES_EQUAL(ref[k], c[static_cast<std::size_t>(k)], 1.0);  // measured within 0.25 px
}

TEST(VisionTool, AloeDisparitiesAgreeWithTheGroundTruth) {
  const Run r =
      run_vision("stereo --left " + kData + "/stereo/aloeL.jpg --right " + kData + "/stereo/aloeR.jpg --gt " +
                 kData + "/stereo/aloeGT.png --json " + std::string(g_dir) + "/aloe.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/aloe.json");
  // Measured: 14365 matched of 18503 positions, 97.97 % within 1 px of the 14024 with a known GT.
  CHECK_TEXT(number(j, "matched") >= 14000, r.output.c_str());
  CHECK(number(j, "within_1px_rate") >= 0.975);
  CHECK(number(j, "gt_known") >= 13700);
  LONGS_EQUAL(static_cast<long>(number(j, "matched")), static_cast<long>(numbers(j, "points").size() / 3));
}

TEST(VisionTool, GrafMatchesAreCheckedAgainstTheGroundTruthHomography) {
  const Run r =
      run_vision("match " + kData + "/images/graf1.png " + kData + "/images/graf3.png --homography " + kData +
                 "/images/H1to3p.xml --json " + std::string(g_dir) + "/graf.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/graf.json");
  // Measured: 2728 / 3594 keypoints, 697 ratio-test (0.8) matches, 404 correct within 3 px
  // (OpenCV 4.6: 686 and 394).
  CHECK_TEXT(number(j, "matches") >= 660, r.output.c_str());
  CHECK(number(j, "correct_matches") >= 394);
  LONGS_EQUAL(2, numbers(j, "keypoints").size());
  LONGS_EQUAL(2, numbers(j, "extraction_ms").size());
}

TEST(VisionTool, FindsAWarpedTextureWhereTheKnownHomographyPutsIt) {
  const Picture object = load(kData + "/textures/butterfly.jpg");  // 493 x 356
  Picture background = blank(640, 480, 0);
  const Picture clutter = load(kData + "/textures/home.jpg");  // 512 x 384, tiled
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      background.gray[static_cast<std::size_t>(y * 640 + x)] =
          clutter.at(x % clutter.width_px, y % clutter.height_px);
    }
  }
  // Scale 0.8, rotation 12 degrees, a little perspective, moved into the scene.
  const double c = 0.8 * std::cos(0.21), s = 0.8 * std::sin(0.21);
  const Matrix3 h = {c, -s, 150.0, s, c, 60.0, 1.5e-4, -1.0e-4, 1.0};
  save(std::string(g_dir) + "/object.png", object);
  save(std::string(g_dir) + "/scene.png", warp_into(object, h, background));
  const Run r = run_vision("find --object " + std::string(g_dir) + "/object.png --scene " +
                           std::string(g_dir) + "/scene.png --json " + g_dir + "/find.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/find.json");
  CHECK_TEXT(number(j, "inliers") >= 480, r.output.c_str());  // measured 521 of 539 matches
  const std::vector<double> corners = numbers(j, "corners");
  LONGS_EQUAL(8, corners.size());
  const Point2d in[4] = {{0, 0}, {493, 0}, {493, 356}, {0, 356}};
  for (int k = 0; k < 4; ++k) {
    Point2d q;
    CHECK(hybridloc::vision::apply_homography(h, in[k], &q));
    DOUBLES_EQUAL(q.x, corners[static_cast<std::size_t>(2 * k)], 0.5);  // measured within 0.1 px
    DOUBLES_EQUAL(q.y, corners[static_cast<std::size_t>(2 * k + 1)], 0.5);
  }
}

TEST(VisionTool, MatchCountsCorrectMatchesUnderAKnownHomography) {
  const Picture a = load(kData + "/textures/messi5.jpg");  // 548 x 342
  const Matrix3 h = {0.9, 0.1, 20.0, -0.08, 0.95, 30.0, 1e-4, 5e-5, 1.0};
  save(std::string(g_dir) + "/a.png", a);
  save(std::string(g_dir) + "/b.png", warp_into(a, h, blank(600, 420, 128)));
  write_h_xml(std::string(g_dir) + "/h.xml", h);
  const Run r =
      run_vision("match " + std::string(g_dir) + "/a.png " + std::string(g_dir) + "/b.png --homography " +
                 std::string(g_dir) + "/h.xml --json " + std::string(g_dir) + "/m.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/m.json");
  const double matches = number(j, "matches"), correct = number(j, "correct_matches");
  // Measured: 394 matches, 385 correct.
  CHECK_TEXT(matches >= 360, r.output.c_str());
  CHECK(correct >= 0.95 * matches);
  // The same pair against a wrong homography: hardly any match is "correct".
  write_h_xml(std::string(g_dir) + "/wrong.xml", Matrix3{1, 0, 40, 0, 1, 0, 0, 0, 1});
  const Run w =
      run_vision("match " + std::string(g_dir) + "/a.png " + std::string(g_dir) + "/b.png --homography " +
                 g_dir + "/wrong.xml --json " + std::string(g_dir) + "/w.json");
  CHECK_EQUAL(0, w.exit_code);
  CHECK(number(slurp(std::string(g_dir) + "/w.json"), "correct_matches") < 0.05 * matches);
}

TEST(VisionTool, StereoOfAShiftedTextureRecoversItsDisparities) {
  // Left: a photograph; right: the same rows shifted by 14 px (top half) and 23 px (bottom half).
  const Picture tex = load(kData + "/textures/board.jpg");  // 640 x 480
  Picture left = tex, right = tex, gt = blank(tex.width_px, tex.height_px, 0);
  const int w = tex.width_px, hgt = tex.height_px;
  for (int y = 0; y < hgt; ++y) {
    const int d = y < hgt / 2 ? 14 : 23;
    for (int x = 0; x < w; ++x) {
      right.gray[static_cast<std::size_t>(y * w + x)] = tex.at(x + d < w ? x + d : w - 1, y);
      // GT is known away from the step (a window there sees both shifts) and where the match exists.
      if (std::abs(y - hgt / 2) > 8 && x >= d)
        gt.gray[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>(d);
    }
  }
  save(std::string(g_dir) + "/l.png", left);
  save(std::string(g_dir) + "/r.png", right);
  save(std::string(g_dir) + "/gt.png", gt);
  const Run r = run_vision("stereo --left " + std::string(g_dir) + "/l.png --right " + std::string(g_dir) +
                           "/r.png --gt " + g_dir + "/gt.png --max-disparity 64 --json " +
                           std::string(g_dir) + "/s.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/s.json");
  // Measured: 3277 matched of 3447 positions, all 3214 with a known disparity within 1 px.
  CHECK_TEXT(number(j, "matched") >= 3100, r.output.c_str());
  CHECK(number(j, "within_1px_rate") >= 0.99);
  CHECK(number(j, "mean_abs_error_px") < 0.3);
}

TEST(VisionTool, BadPicturesGiveAClearErrorAndExitOne) {
  // Truncated PNG.
  const Picture p = load(kData + "/images/box.png");
  save(std::string(g_dir) + "/box.png", p);
  std::string bytes = slurp(std::string(g_dir) + "/box.png");
  {
    std::ofstream f(std::string(g_dir) + "/cut.png", std::ios::binary);
    f << bytes.substr(0, bytes.size() / 3);
  }
  Run r = run_vision("find --object " + std::string(g_dir) + "/cut.png --scene " + kData +
                     "/images/box_in_scene.png --json " + std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "cut.png: truncated or corrupt picture"), r.output.c_str());
  // A zero-size picture.
  {
    std::ofstream f(std::string(g_dir) + "/zero.pgm", std::ios::binary);
    f << "P5\n0 0\n255\n";
  }
  r = run_vision("match " + std::string(g_dir) + "/zero.pgm " + std::string(g_dir) + "/box.png --json " +
                 std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "zero.pgm: "), r.output.c_str());
  // An empty file and a directory.
  { std::ofstream f(std::string(g_dir) + "/empty.png"); }
  r = run_vision("match " + std::string(g_dir) + "/empty.png " + std::string(g_dir) + "/box.png --json " +
                 std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "empty.png: empty file"), r.output.c_str());
  r = run_vision("match " + std::string(g_dir) + " " + std::string(g_dir) + "/box.png --json " +
                 std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "is a directory"), r.output.c_str());
  // Over capacity: 1400 px wide is more than the 1300 px a doubled first octave allows.
  save(std::string(g_dir) + "/wide.png", blank(1400, 64, 90));
  r = run_vision("match " + std::string(g_dir) + "/wide.png " + std::string(g_dir) + "/box.png --json " +
                 std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "wide.png: picture of 1400 x 64 px is over the vision tool's capacity of 1300 x 1120 px"),
             r.output.c_str());
  // A stereo pair of different sizes.
  save(std::string(g_dir) + "/small.png", blank(320, 240, 90));
  r = run_vision("stereo --left " + std::string(g_dir) + "/box.png --right " + std::string(g_dir) +
                 "/small.png --json " + std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "a rectified stereo pair has equal sizes"), r.output.c_str());
  // A homography file that is not one.
  r = run_vision("match " + std::string(g_dir) + "/box.png " + std::string(g_dir) + "/box.png --homography " +
                 std::string(g_dir) + "/box.png --json " + std::string(g_dir) + "/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "not an OpenCV FileStorage XML file"), r.output.c_str());
  // An output that cannot be written.
  r = run_vision("find --object " + std::string(g_dir) + "/box.png --scene " + kData +
                 "/images/box_in_scene.png --json " + g_dir + "/no/such/dir/o.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "cannot be opened for writing"), r.output.c_str());
}

TEST(VisionTool, NothingToFindIsAFailureWithTheJsonWritten) {
  save(std::string(g_dir) + "/flat.png", blank(200, 150, 77));
  const Run r = run_vision("find --object " + std::string(g_dir) + "/flat.png --scene " + kData +
                           "/images/box_in_scene.png --json " + std::string(g_dir) + "/f.json");
  CHECK_EQUAL(1, r.exit_code);
  CHECK_TEXT(has(r, "no homography found"), r.output.c_str());
  const std::string j = slurp(std::string(g_dir) + "/f.json");
  CHECK(j.find("\"found\":false") != std::string::npos);
}

TEST(VisionTool, BadCommandLinesExitTwoWithUsage) {
  Run r = run_vision("");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "no command") && has(r, "usage:"), r.output.c_str());
  r = run_vision("frobnicate");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "unknown command 'frobnicate'"), r.output.c_str());
  r = run_vision("match a.png --json o.json");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "match needs two pictures A B"), r.output.c_str());
  r = run_vision("find --object a.png --scene b.png");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "find needs --json OUT"), r.output.c_str());
  r = run_vision("stereo --left a.png --right b.png --json o.json --descriptor surf");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "--descriptor must be pca-sift or sift, not 'surf'"), r.output.c_str());
  r = run_vision("stereo --left a.png --right b.png --json o.json --max-disparity 9999");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "--max-disparity must be a number"), r.output.c_str());
  r = run_vision("find --object a.png --scene b.png --json o.json --ratio");
  CHECK_EQUAL(2, r.exit_code);
  CHECK_TEXT(has(r, "option --ratio needs a value"), r.output.c_str());
}

TEST(VisionTool, PcaSiftDescriptorsAlsoFindTheBox) {
  const Run r = run_vision("find --descriptor pca-sift --object " + kData + "/images/box.png --scene " +
                           kData + "/images/box_in_scene.png --json " + std::string(g_dir) + "/box.json");
  CHECK_EQUAL(0, r.exit_code);
  const std::string j = slurp(std::string(g_dir) + "/box.json");
  CHECK(j.find("\"descriptor\":\"pca-sift\"") != std::string::npos);
  CHECK_TEXT(number(j, "inliers") >= 68, r.output.c_str());  // measured 75 of 85 matches
}
