// The rendered camera (host_sim renderer.h, textures.h): a textured panel at a known distance
// lands on the expected pixels with the expected size and orientation and is labelled in the
// object-id image; stereo disparity of a rendered plane is f B / Z; the z-buffer hides the far
// surface; the geometry is the feature-level camera's; noise is deterministic per seed; far
// textures do not alias; the home's pictures load and a missing picture is a clear error.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::sim;

namespace {

constexpr double kRobotX = 10000.0, kRobotY = 10000.0;

// An empty 20 m x 20 m world with the default camera (f 500 px, 640 x 480, centre (319.5, 239.5)).
World open_world() {
  World w;
  w.name = "open";
  w.width_mm = 20000.0;
  w.height_mm = 20000.0;
  return w;
}

// A panel whose front face is `distance_mm` from the robot's camera along world bearing
// bearing_rad, facing the camera, centred at height centre_z_mm.
ObjectSpec facing_panel(double bearing_rad, double distance_mm, double width_mm, double height_mm,
                        double centre_z_mm) {
  ObjectSpec o;
  o.label = "P";
  o.kind = ObjectKind::kPanel;
  o.depth_mm = 20.0;
  o.width_mm = width_mm;
  o.height_mm = height_mm;
  o.x_mm = kRobotX + (distance_mm + 10.0) * std::cos(bearing_rad);
  o.y_mm = kRobotY + (distance_mm + 10.0) * std::sin(bearing_rad);
  o.base_z_mm = centre_z_mm - 0.5 * height_mm;
  o.yaw_rad = bearing_rad + algo::kPi;
  return o;
}

// Four flat quadrants: top-left 40, top-right 220, bottom-left 110, bottom-right 170.
Picture quadrants() {
  Picture p;
  p.width_px = 64;
  p.height_px = 48;
  for (int y = 0; y < p.height_px; ++y) {
    for (int x = 0; x < p.width_px; ++x) {
      const bool right = x >= 32, bottom = y >= 24;
      p.gray.push_back(static_cast<std::uint8_t>(bottom ? (right ? 170 : 110) : (right ? 220 : 40)));
    }
  }
  return p;
}

// Independent uniform gray levels per texel (a deterministic linear congruential stream).
Picture white_noise(int side_px) {
  Picture p;
  p.width_px = p.height_px = side_px;
  std::uint64_t state = 12345;
  for (int i = 0; i < side_px * side_px; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    p.gray.push_back(static_cast<std::uint8_t>((state >> 33) & 0xFF));
  }
  return p;
}

Picture checkerboard(int side_px) {
  Picture p;
  p.width_px = p.height_px = side_px;
  for (int y = 0; y < side_px; ++y) {
    for (int x = 0; x < side_px; ++x) p.gray.push_back(static_cast<std::uint8_t>(((x + y) % 2) * 255));
  }
  return p;
}

TextureSet one_picture(Picture p, std::size_t objects) {
  TextureSet t;
  t.pictures.emplace_back(std::move(p), false);
  t.paths.push_back("memory");
  t.object_picture.assign(objects, 0);
  return t;
}

struct Box {
  int x_min = 1 << 30, x_max = -1, y_min = 1 << 30, y_max = -1, count = 0;
  double sum_x = 0, sum_y = 0;
};

Box object_box(const RenderedView& v, int object) {
  Box b;
  for (int y = 0; y < v.height_px; ++y) {
    for (int x = 0; x < v.width_px; ++x) {
      if (v.object_at(x, y) != object) continue;
      b.x_min = std::min(b.x_min, x);
      b.x_max = std::max(b.x_max, x);
      b.y_min = std::min(b.y_min, y);
      b.y_max = std::max(b.y_max, y);
      b.sum_x += x;
      b.sum_y += y;
      ++b.count;
    }
  }
  return b;
}

// Zero-mean normalized cross-correlation of (2r+1)^2 windows at left (x, y) and right (x - d, y).
double zncc(const RenderedView& l, const RenderedView& r, int x, int y, int d, int radius) {
  double sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
  int n = 0;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const double a = l.gray_at(x + dx, y + dy), b = r.gray_at(x + dx - d, y + dy);
      sl += a;
      sr += b;
      sll += a * a;
      srr += b * b;
      slr += a * b;
      ++n;
    }
  }
  const double cov = slr - sl * sr / n, vl = sll - sl * sl / n, vr = srr - sr * sr / n;
  return vl > 0 && vr > 0 ? cov / std::sqrt(vl * vr) : -1.0;
}

double stddev_in(const RenderedView& v, int x0, int x1, int y0, int y1) {
  double s = 0, ss = 0;
  int n = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      s += v.gray_at(x, y);
      ss += static_cast<double>(v.gray_at(x, y)) * v.gray_at(x, y);
      ++n;
    }
  }
  const double m = s / n;
  return std::sqrt(std::max(0.0, ss / n - m * m));
}

}  // namespace

TEST_GROUP(Renderer){};

TEST(Renderer, PanelAtKnownDistanceCoversTheExpectedPixelsUprightAndLabelled) {
  World w = open_world();
  const double heading = 0.5;  // the robot's heading; pan direction 2 of 8 looks 90 deg to its left
  const double bearing = heading + algo::kPi / 2;
  w.objects.push_back(facing_panel(bearing, 2000.0, 800.0, 600.0, w.camera.height_mm));
  const TextureSet textures = one_picture(quadrants(), 1);
  const Renderer r(w, textures);
  RenderedView v;
  RenderOptions o;
  o.noise = false;
  r.render_eye(algo::Pose2{kRobotX, kRobotY, heading}, 2, Eye::kLeft, o, &v);
  LONGS_EQUAL(640, v.width_px);
  LONGS_EQUAL(480, v.height_px);
  // f w / Z = 500 * 800 / 2000 = 200 px wide, 150 px high, centred on (319.5, 239.5):
  // pixel centres 220..419 and 165..314.
  const Box b = object_box(v, 0);
  LONGS_EQUAL(220, b.x_min);
  LONGS_EQUAL(419, b.x_max);
  LONGS_EQUAL(165, b.y_min);
  LONGS_EQUAL(314, b.y_max);
  LONGS_EQUAL(200 * 150, b.count);
  DOUBLES_EQUAL(2000.0, v.depth_at(320, 240), 0.5);
  LONGS_EQUAL(-1, v.object_at(200, 240));  // beside the panel: the floor, the ceiling, no object
  // Upright, not mirrored: the picture's quadrants keep their places (one light factor for the face).
  const int tl = v.gray_at(270, 200), tr = v.gray_at(370, 200), bl = v.gray_at(270, 280),
            br = v.gray_at(370, 280);
  CHECK(tl < bl && bl < br && br < tr);
  DOUBLES_EQUAL(220.0 / 40.0, static_cast<double>(tr) / tl, 0.15);
}

TEST(Renderer, PanelCentreProjectsWhereTheFeatureCameraPutsIt) {
  // camera_sim.cpp: for a point at robot-frame bearing b and range rho, in pan direction k,
  // off = b - 2 pi k / 8, x = -rho sin(off), z = rho cos(off), y = -(z_w - height); u = f x / z.
  World w = open_world();
  const double heading = -2.0, off = algo::deg_to_rad(12.0);
  const int direction = 3;
  const double bearing = heading + 2.0 * algo::kPi * direction / 8 + off;
  const double rho = 2500.0, z_w = 1500.0;
  w.objects.push_back(facing_panel(bearing, rho, 120.0, 120.0, z_w));
  const TextureSet textures = one_picture(quadrants(), 1);
  const Renderer r(w, textures);
  RenderedView v;
  RenderOptions o;
  o.noise = false;
  r.render_eye(algo::Pose2{kRobotX, kRobotY, heading}, direction, Eye::kLeft, o, &v);
  const double x = -rho * std::sin(off), z = rho * std::cos(off), y = -(z_w - w.camera.height_mm);
  const Box b = object_box(v, 0);
  CHECK(b.count > 100);
  DOUBLES_EQUAL(w.camera.cx_px + w.camera.focal_px * x / z, b.sum_x / b.count, 0.5);
  DOUBLES_EQUAL(w.camera.cy_px + w.camera.focal_px * y / z, b.sum_y / b.count, 0.5);
}

TEST(Renderer, StereoDisparityOfAPlaneIsFocalTimesBaselineOverDepth) {
  World w = open_world();
  const double depth_mm = 3000.0;
  w.objects.push_back(facing_panel(0.0, depth_mm, 4000.0, 2400.0, w.camera.height_mm));
  const TextureSet textures = one_picture(white_noise(256), 1);  // 2.6 px a texel
  const Renderer r(w, textures);
  RenderedView left, right;
  RenderOptions o;  // gray noise on, as the camera gives it
  r.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kLeft, o, &left);
  r.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kRight, o, &right);
  const double expected = w.camera.focal_px * w.camera.baseline_mm / depth_mm;  // 20 px
  std::vector<double> errors;
  for (int y = 60; y <= 420; y += 40) {
    for (int x = 80; x <= 600; x += 40) {
      int best = -1;
      double best_score = -2.0, scores[64] = {};
      for (int d = 5; d <= 40; ++d) {
        scores[d] = zncc(left, right, x, y, d, 6);
        if (scores[d] > best_score) {
          best_score = scores[d];
          best = d;
        }
      }
      CHECK(best > 5 && best < 40);
      const double a = scores[best - 1], b = scores[best], c = scores[best + 1];
      const double sub = best + 0.5 * (a - c) / (a - 2 * b + c);
      errors.push_back(std::fabs(sub - expected));
    }
  }
  std::sort(errors.begin(), errors.end());
  // Measured with gray noise sigma 2: 90 % within 0.03 px, worst 0.064 px over these 140 windows
  // (without noise 0.027 and 0.055 px: what is left is the sub-pixel parabola's own bias).
  CHECK(errors[errors.size() * 9 / 10] < 0.05);
  CHECK(errors.back() < 0.1);
}

TEST(Renderer, TheNearerSurfaceHidesTheFartherWhateverTheOrder) {
  World w = open_world();
  w.objects.push_back(facing_panel(0.0, 3000.0, 1600.0, 1200.0, w.camera.height_mm));  // far
  w.objects.push_back(facing_panel(0.0, 1500.0, 400.0, 300.0, w.camera.height_mm));    // near
  w.objects[1].label = "Q";
  const TextureSet textures = one_picture(quadrants(), 2);
  RenderOptions o;
  o.noise = false;
  RenderedView v, swapped;
  const Renderer r(w, textures);
  r.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kLeft, o, &v);
  LONGS_EQUAL(1, v.object_at(320, 240));
  DOUBLES_EQUAL(1500.0, v.depth_at(320, 240), 0.5);
  // Beyond the near panel (67 px half width at 1500 mm), within the far one (133 px at 3000 mm).
  LONGS_EQUAL(0, v.object_at(320 + 100, 240));
  DOUBLES_EQUAL(3000.0, v.depth_at(320 + 100, 240), 1.0);
  // The near panel drawn first: the same picture.
  World w2 = w;
  std::swap(w2.objects[0], w2.objects[1]);
  const Renderer r2(w2, textures);
  r2.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kLeft, o, &swapped);
  for (std::size_t k = 0; k < v.object.size(); ++k) {
    const int remapped = swapped.object[k] < 0 ? -1 : 1 - swapped.object[k];
    if (remapped != v.object[k] || swapped.gray[k] != v.gray[k])
      FAIL("the drawing order changed the picture");
  }
}

TEST(Renderer, GrayNoiseIsDeterministicPerSeedWithTheConfiguredSigma) {
  World w = open_world();
  w.camera.gray_noise_sigma = 3.0;
  const TextureSet textures;
  const Renderer r(w, textures);
  RenderedView a, b, c;
  RenderOptions o;
  o.seed = 7;
  const algo::Pose2 pose{kRobotX, kRobotY, 1.0};
  r.render_eye(pose, 1, Eye::kLeft, o, &a);
  r.render_eye(pose, 1, Eye::kLeft, o, &b);
  CHECK(a.gray == b.gray);
  o.seed = 8;
  r.render_eye(pose, 1, Eye::kLeft, o, &c);
  double ss = 0.0;
  for (std::size_t k = 0; k < a.gray.size(); ++k) {
    const double d = static_cast<double>(a.gray[k]) - c.gray[k];
    ss += d * d;
  }
  // The difference of two independent noises has sigma * sqrt(2); rounding adds 1/12 per image.
  const double sigma = std::sqrt(ss / static_cast<double>(a.gray.size()) / 2.0 - 1.0 / 12.0);
  DOUBLES_EQUAL(3.0, sigma, 0.1);
}

TEST(Renderer, FarFineTextureIsAveragedNotAliased) {
  // A 1-texel checkerboard 512 texels across an 800 mm panel 6 m away: ~7.7 texels a pixel.
  World w = open_world();
  w.objects.push_back(facing_panel(0.0, 6000.0, 800.0, 800.0, w.camera.height_mm));
  const TextureSet textures = one_picture(checkerboard(512), 1);
  const Renderer r(w, textures);
  RenderedView mip, plain;
  RenderOptions o;
  o.noise = false;
  r.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kLeft, o, &mip);
  o.mipmap = false;
  r.render_eye(algo::Pose2{kRobotX, kRobotY, 0.0}, 0, Eye::kLeft, o, &plain);
  const Box b = object_box(mip, 0);
  CHECK(b.x_max - b.x_min > 60);
  const int x0 = b.x_min + 3, x1 = b.x_max - 3, y0 = b.y_min + 3, y1 = b.y_max - 3;
  // Measured: 0.0 gray levels mip-mapped (every pixel the checkerboard's mean), 32 with bilinear
  // sampling of the full-size picture (each pixel picks whatever texels it lands on).
  CHECK(stddev_in(mip, x0, x1, y0, y1) < 1.0);
  CHECK(stddev_in(plain, x0, x1, y0, y1) > 20.0);
}

TEST(Renderer, TheHomePicturesLoadOnePerObject) {
  const World home = builtin_home();
  TextureSet t;
  std::string error;
  CHECK_TRUE_TEXT(load_textures(home, std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/textures", &t, &error),
                  error.c_str());
  LONGS_EQUAL(home.objects.size(), t.object_picture.size());
  LONGS_EQUAL(home.objects.size(), t.pictures.size());  // no two labels share a picture
  for (std::size_t i = 0; i < t.pictures.size(); ++i) CHECK(t.pictures[i].width_px() >= 250);
  const Renderer r(home, t);
  RenderedView v;
  r.render_eye(home.nodes[1].pose, 0, Eye::kLeft, RenderOptions(), &v);
  int labelled = 0;
  for (std::int16_t id : v.object) labelled += id >= 0 ? 1 : 0;
  CHECK(labelled > 1000);  // the hall's east view shows objects
}

TEST(Renderer, AMissingPictureNamesTheWorldFileLineAndPath) {
  const std::string text =
      "world t 5000 5000\n"
      "# a comment\n"
      "object A panel 100 100 800 0 800 20 1000 80 101 texture=butterfly.jpg\n"
      "object B panel 900 100 800 0 800 20 1000 80 102 texture=no_such_picture.png\n";
  World w;
  std::string error;
  CHECK_TRUE(parse_world(text, "dir/t.world", &w, &error));
  TextureSet t;
  CHECK_FALSE(load_textures(w, std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/textures", &t, &error));
  STRCMP_CONTAINS("dir/t.world:4: object B: texture 'no_such_picture.png': ", error.c_str());
  STRCMP_CONTAINS("/textures/no_such_picture.png", error.c_str());
  // Without a directory given, the world's own `textures` record (relative to the file) is used.
  CHECK_TRUE(parse_world("textures pics\n" + text, "dir/t.world", &w, &error));
  STRCMP_EQUAL("dir/pics", textures_dir_for(w, "").c_str());
  CHECK_FALSE(load_textures(w, "", &t, &error));
  STRCMP_CONTAINS("dir/t.world:4: object A: texture 'butterfly.jpg': dir/pics/butterfly.jpg", error.c_str());
}
