// The world file: the formatted home parses back to the same world, and every
// kind of malformed line is reported with its file name and line number.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

// Field-by-field comparison; angles to tol_rad, everything else exactly.
bool same_polygon(const Polygon& a, const Polygon& b) {
  if (a.vertices_mm.size() != b.vertices_mm.size()) return false;
  for (std::size_t i = 0; i < a.vertices_mm.size(); ++i) {
    if (a.vertices_mm[i].x_mm != b.vertices_mm[i].x_mm || a.vertices_mm[i].y_mm != b.vertices_mm[i].y_mm) {
      return false;
    }
  }
  return true;
}

bool near(double a, double b, double tol) {
  return std::fabs(a - b) <= tol;
}

std::string first_difference(const World& a, const World& b, double tol_rad) {
  if (a.name != b.name || a.width_mm != b.width_mm || a.height_mm != b.height_mm) return "header";
  if (a.clutter_seed != b.clutter_seed) return "clutter_seed";
  const CameraSpec &ca = a.camera, &cb = b.camera;
  if (ca.directions != cb.directions || ca.hfov_deg != cb.hfov_deg || ca.vfov_deg != cb.vfov_deg ||
      ca.height_mm != cb.height_mm || ca.max_range_mm != cb.max_range_mm ||
      ca.max_incidence_deg != cb.max_incidence_deg || ca.detection_probability != cb.detection_probability ||
      ca.descriptor_noise != cb.descriptor_noise || ca.focal_px != cb.focal_px ||
      ca.baseline_mm != cb.baseline_mm || ca.disparity_noise_px != cb.disparity_noise_px ||
      ca.pixel_noise_px != cb.pixel_noise_px || ca.clutter_per_m != cb.clutter_per_m ||
      ca.image_width_px != cb.image_width_px || ca.image_height_px != cb.image_height_px ||
      ca.cx_px != cb.cx_px || ca.cy_px != cb.cy_px || ca.gray_noise_sigma != cb.gray_noise_sigma) {
    return "camera";
  }
  if (a.textures_dir != b.textures_dir) return "textures";
  if (a.lasers.size() != b.lasers.size()) return "laser count";
  for (std::size_t i = 0; i < a.lasers.size(); ++i) {
    const LaserSpec &la = a.lasers[i], &lb = b.lasers[i];
    if (la.mount.x_mm != lb.mount.x_mm || la.mount.y_mm != lb.mount.y_mm ||
        !near(la.mount.theta_rad, lb.mount.theta_rad, tol_rad) || la.height_mm != lb.height_mm ||
        la.fov_deg != lb.fov_deg || la.step_deg != lb.step_deg || la.max_range_mm != lb.max_range_mm ||
        la.noise_sigma_mm != lb.noise_sigma_mm || la.spurious_rate != lb.spurious_rate) {
      return "laser " + std::to_string(i);
    }
  }
  if (a.obstacles.size() != b.obstacles.size()) return "obstacle count";
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    if (a.obstacles[i].name != b.obstacles[i].name || a.obstacles[i].height_mm != b.obstacles[i].height_mm ||
        !same_polygon(a.obstacles[i].shape, b.obstacles[i].shape)) {
      return "obstacle " + a.obstacles[i].name;
    }
  }
  if (a.objects.size() != b.objects.size()) return "object count";
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const ObjectSpec &oa = a.objects[i], &ob = b.objects[i];
    if (oa.label != ob.label || oa.kind != ob.kind || oa.x_mm != ob.x_mm || oa.y_mm != ob.y_mm ||
        oa.base_z_mm != ob.base_z_mm || !near(oa.yaw_rad, ob.yaw_rad, tol_rad) ||
        oa.width_mm != ob.width_mm || oa.depth_mm != ob.depth_mm || oa.height_mm != ob.height_mm ||
        oa.feature_count != ob.feature_count || oa.appearance_seed != ob.appearance_seed ||
        oa.present != ob.present || oa.texture != ob.texture) {
      return "object " + oa.label;
    }
  }
  if (a.nodes.size() != b.nodes.size()) return "node count";
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const NodeSpec &na = a.nodes[i], &nb = b.nodes[i];
    if (na.name != nb.name || na.pose.x_mm != nb.pose.x_mm || na.pose.y_mm != nb.pose.y_mm ||
        !near(na.pose.theta_rad, nb.pose.theta_rad, tol_rad) || !same_polygon(na.region, nb.region)) {
      return "node " + na.name;
    }
  }
  if (a.people.size() != b.people.size()) return "people count";
  for (std::size_t i = 0; i < a.people.size(); ++i) {
    const PersonSpec &pa = a.people[i], &pb = b.people[i];
    if (pa.x_mm != pb.x_mm || pa.y_mm != pb.y_mm || pa.radius_mm != pb.radius_mm ||
        pa.height_mm != pb.height_mm) {
      return "person " + std::to_string(i);
    }
  }
  return "";
}

const char* const kHeader =
    "# a test world\n"
    "world test 10000 5000\n";

// Parses kHeader + body; returns the error ("" when it parsed).
std::string parse_error(const std::string& body) {
  World w;
  std::string error;
  if (parse_world(std::string(kHeader) + body, "test.world", &w, &error)) return "";
  return error;
}

void check_error(const std::string& body, const char* where, const char* what) {
  const std::string error = parse_error(body);
  if (error.find(where) != 0 || error.find(what) == std::string::npos) {
    FAIL(("line:\n" + body + "\ngave error '" + error + "', expected '" + where + " ... " + what + "'")
             .c_str());
  }
}

}  // namespace

TEST_GROUP(WorldFile){};

TEST(WorldFile, FormattedHomeParsesBackToTheSameWorld) {
  const World home = builtin_home();
  const std::string text = format_world(home);
  World parsed;
  std::string error = "unset";
  CHECK_TRUE(parse_world(text, "home.world", &parsed, &error));
  STRCMP_EQUAL("", error.c_str());
  STRCMP_EQUAL("", first_difference(home, parsed, 0.0).c_str());  // exact, angles included
  STRCMP_EQUAL(text.c_str(), format_world(parsed).c_str());
}

TEST(WorldFile, EveryFieldSurvivesARoundTrip) {
  World w;
  w.name = "odd";
  w.width_mm = 1234.5678;
  w.height_mm = 0.1 + 0.2;  // not exactly representable in short decimal
  w.clutter_seed = 4294967295u;
  w.camera.directions = 6;
  w.camera.hfov_deg = 72.25;
  w.camera.detection_probability = 1.0 / 3.0;
  w.camera.clutter_per_m = 0.0;
  LaserSpec l;
  l.mount = algo::Pose2{12.5, -3.25, 0.123456789};
  l.fov_deg = 270.0;
  l.step_deg = 0.25;
  w.lasers.push_back(l);
  w.obstacles.push_back(Obstacle{"tri", Polygon{{{0, 0}, {1000, 0}, {500, 866.0254037844386}}}, 750.0});
  ObjectSpec o;
  o.label = "chair-2";
  o.kind = ObjectKind::kBox;
  o.x_mm = -1.0 / 7.0;
  o.yaw_rad = -2.5;
  o.present = false;
  o.appearance_seed = 0;
  o.texture = "pictures/chair.png";
  w.objects.push_back(o);
  w.textures_dir = "/srv/textures";
  w.camera.image_width_px = 320;
  w.camera.image_height_px = 241;
  w.camera.cx_px = 160.25;
  w.camera.cy_px = 1.0 / 3.0;
  w.camera.gray_noise_sigma = 0.0;
  w.nodes.push_back(NodeSpec{"n0", algo::Pose2{1, 2, 3.0}, Polygon{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}}});
  w.people.push_back(PersonSpec{100, 200, 150, 1100});

  World parsed;
  std::string error;
  CHECK_TRUE(parse_world(format_world(w), "odd.world", &parsed, &error));
  STRCMP_EQUAL("", error.c_str());
  STRCMP_EQUAL("", first_difference(w, parsed, 1e-14).c_str());
  CHECK_FALSE(parsed.objects[0].present);
  STRCMP_EQUAL("pictures/chair.png", parsed.objects[0].texture.c_str());
}

TEST(WorldFile, RenderedCameraFieldsHaveDefaultsAndOldFilesStayValid) {
  World w;
  std::string error;
  // A world file of before the rendered camera: no texture, no image keys.
  CHECK_TRUE(
      parse_world("world w 100 200\ncamera focal_px=400\nobject A panel 0 0 0 0 100 20 100 10 1 absent\n",
                  "old.world", &w, &error));
  LONGS_EQUAL(640, w.camera.image_width_px);
  LONGS_EQUAL(480, w.camera.image_height_px);
  DOUBLES_EQUAL(319.5, w.camera.cx_px, 0.0);
  DOUBLES_EQUAL(239.5, w.camera.cy_px, 0.0);
  DOUBLES_EQUAL(2.0, w.camera.gray_noise_sigma, 0.0);
  STRCMP_EQUAL("", w.objects[0].texture.c_str());
  CHECK_FALSE(w.objects[0].present);
  LONGS_EQUAL(3, w.objects[0].source_line);
  STRCMP_EQUAL("old.world", w.source_name.c_str());
  // The principal point follows the image size unless given; options come in either order.
  CHECK_TRUE(
      parse_world("world w 100 200\ncamera image_width_px=320 image_height_px=240 cy_px=100\n"
                  "object A box 0 0 0 0 100 20 100 10 1 absent texture=x.png\n",
                  "new.world", &w, &error));
  DOUBLES_EQUAL(159.5, w.camera.cx_px, 0.0);
  DOUBLES_EQUAL(100.0, w.camera.cy_px, 0.0);
  STRCMP_EQUAL("x.png", w.objects[0].texture.c_str());
}

TEST(WorldFile, MalformedRenderedCameraFieldsNameTheirLine) {
  check_error("camera image_width_px=640.5\n", "test.world:3:", "image_width_px must be an integer");
  check_error("camera image_height_px=8\n", "test.world:3:", "outside");
  check_error("camera gray_noise_sigma=-1\n", "test.world:3:", "outside");
  check_error("object A panel 0 0 0 0 100 20 100 10 1 texture=\n", "test.world:3:", "texture= needs a file");
  check_error("object A panel 0 0 0 0 100 20 100 10 1 texture=a.png texture=b.png\n",
              "test.world:3:", "each at most once");
  check_error(
      "object A panel 0 0 0 0 100 20 100 10 1 texture=a.png\nobject B panel 0 0 0 0 100 20 100 10 2 "
      "texture=a.png\n",
      "test.world:4:", "share a picture must share a label");
  check_error(
      "object A panel 0 0 0 0 100 20 100 10 1 texture=a.png\nobject A panel 0 0 0 0 100 20 100 10 1 "
      "texture=b.png\n",
      "test.world:4:", "another appearance");
  check_error("textures a\ntextures b\n", "test.world:4:", "second 'textures'");
  check_error("textures\n", "test.world:3:", "needs 1 values");
}

TEST(WorldFile, CommentsBlankLinesAndCrLfAreAccepted) {
  World w;
  std::string error;
  CHECK_TRUE(
      parse_world("\r\n  # comment\r\nworld w 100 200 # trailing comment\r\n\r\n"
                  "person 1 2 3\r\nclutter_seed 9\r\n",
                  "crlf.world", &w, &error));
  STRCMP_EQUAL("w", w.name.c_str());
  DOUBLES_EQUAL(200.0, w.height_mm, 0.0);
  LONGS_EQUAL(1, w.people.size());
  DOUBLES_EQUAL(1750.0, w.people[0].height_mm, 0.0);  // default height
  LONGS_EQUAL(9, w.clutter_seed);
  CHECK_TRUE(w.lasers.empty());  // a world without laser records has no lasers
}

TEST(WorldFile, EachMalformedRecordNamesItsLine) {
  check_error("frobnicate 1 2\n", "test.world:3:", "unknown record 'frobnicate'");
  check_error("world again 1 1\n", "test.world:3:", "second 'world'");
  check_error("laser 150 0 0 300 180 0.5 8000 10\n", "test.world:3:", "needs 9 values");
  check_error("laser 150 0 zero 300 180 0.5 8000 10 0.01\n", "test.world:3:", "'zero' is not a number");
  check_error("laser 150 0 0 300 180 0.5 8000 10 1.5\n", "test.world:3:", "SPURIOUS");
  check_error("laser 0 0 0 300 180 0.0001 8000 10 0.01\n", "test.world:3:", "beams");
  check_error("obstacle wall 2500 0 0 100 0\n", "test.world:3:", "at least 3 vertices");
  check_error("obstacle wall 2500 0 0 100 0 100\n", "test.world:3:", "odd number of coordinates");
  check_error("obstacle wall 2500 0 0 100 0 200 0\n", "test.world:3:", "zero area");
  check_error("obstacle wall -5 0 0 100 0 100 100\n", "test.world:3:", "HEIGHT_MM");
  check_error("object ABCDEFGHIJKLMNOP panel 0 0 0 0 100 20 100 10 1\n", "test.world:3:", "longer than 15");
  check_error("object A panel 0 0 0 0 100 20 100 257 1\n", "test.world:3:", "FEATURES");
  check_error("object A panel 0 0 0 0 100 20 100 0 1\n", "test.world:3:", "FEATURES");
  check_error("object A panel 0 0 0 0 100 20 100 10.5 1\n", "test.world:3:", "not an integer");
  check_error("object A sphere 0 0 0 0 100 20 100 10 1\n", "test.world:3:", "neither 'box' nor 'panel'");
  check_error("object A panel 0 0 0 0 100 20 100 10 1 gone\n", "test.world:3:", "needs 11 values");
  check_error("object A panel nan 0 0 0 100 20 100 10 1\n", "test.world:3:", "not a finite number");
  check_error("object A panel 0 0 0 0 100 20 100 10 1\nobject A panel 0 0 0 0 200 20 100 10 1\n",
              "test.world:4:", "another appearance");
  check_error("node n 0 0 0 0 0 1000 0 1000 1000\n", "test.world:3:", "'node' needs");
  check_error("node n 0 0 0 region 0 0 1000 0 1000 1000\n# fine\nnode n 5 5 0 region 0 0 9 0 9 9\n",
              "test.world:5:", "used twice");
  check_error("node a_very_long_node_name 0 0 0 region 0 0 1000 0 1000 1000\n",
              "test.world:3:", "longer than 15");
  check_error("person 1 2\n", "test.world:3:", "needs 3 or 4 values");
  check_error("person 1 2 0\n", "test.world:3:", "RADIUS_MM");
  check_error("camera hfov_deg=60 bogus=1\n", "test.world:3:", "unknown key 'bogus'");
  check_error("camera hfov_deg\n", "test.world:3:", "KEY=VALUE");
  check_error("camera hfov_deg=60 hfov_deg=50\n", "test.world:3:", "given twice");
  check_error("camera detection_probability=1.5\n", "test.world:3:", "outside");
  check_error("camera directions=2.5\n", "test.world:3:", "integer");
  check_error("camera\ncamera\n", "test.world:4:", "second 'camera'");
  check_error("clutter_seed -1\n", "test.world:3:", "outside");
  check_error("clutter_seed 1 2\n", "test.world:3:", "needs 1 values");
}

TEST(WorldFile, MissingWorldRecordIsAnError) {
  World w;
  std::string error;
  CHECK_FALSE(parse_world("# nothing\nperson 1 2 3\n", "empty.world", &w, &error));
  STRCMP_CONTAINS("empty.world:2:", error.c_str());
  STRCMP_CONTAINS("without a 'world' record", error.c_str());
}

TEST(WorldFile, GarbageNeverCrashesAndLeavesTheOutputAlone) {
  World w = builtin_home();
  std::string error;
  const char raw[] = "\x01\xff\xfe world\0 3 ### \n\x7f";
  const std::string garbage(raw, sizeof raw - 1);
  CHECK_FALSE(parse_world(garbage, "bin", &w, &error));
  STRCMP_CONTAINS("bin:1:", error.c_str());
  LONGS_EQUAL(5, w.nodes.size());  // unchanged on failure
  CHECK_FALSE(parse_world("world x 1 1\n", "null", nullptr, &error));
  CHECK_FALSE(parse_world("world x 1e999 1\n", "big", &w, &error));
  STRCMP_CONTAINS("big:1:", error.c_str());
  CHECK_TRUE(parse_world("world x 1 1\n", "no-error-string", &w, nullptr));
}

TEST(WorldFile, LoadWorldReportsAMissingFile) {
  World w;
  std::string error;
  CHECK_FALSE(load_world("/nonexistent/dir/home.world", &w, &error));
  STRCMP_CONTAINS("/nonexistent/dir/home.world", error.c_str());
  STRCMP_CONTAINS("cannot open", error.c_str());
}

TEST(WorldFile, TheDocumentedHomeExcerptParsesAndMatchesTheBuiltinHome) {
  const std::string doc_path = std::string(HYBRIDLOC_SOURCE_DIR) + "/docs/world-format.md";
  std::ifstream f(doc_path);
  CHECK_TRUE(static_cast<bool>(f));
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string doc = ss.str();
  const std::size_t intro = doc.find("The home as a world file");
  CHECK(intro != std::string::npos);
  const std::size_t start = doc.find("```\n", intro) + 4;
  const std::size_t end = doc.find("```", start);
  CHECK(end != std::string::npos);
  World excerpt;
  std::string error;
  CHECK_TRUE(parse_world(doc.substr(start, end - start), "world-format.md", &excerpt, &error));
  STRCMP_EQUAL("", error.c_str());
  const World home = builtin_home();
  World expected = home;
  expected.obstacles = excerpt.obstacles;  // the excerpt leaves some out
  STRCMP_EQUAL("", first_difference(expected, excerpt, 0.0).c_str());
  for (const Obstacle& o : excerpt.obstacles) {
    bool found = false;
    for (const Obstacle& h : home.obstacles)
      found = found || (h.name == o.name && same_polygon(h.shape, o.shape));
    CHECK_TRUE(found);
  }
}
