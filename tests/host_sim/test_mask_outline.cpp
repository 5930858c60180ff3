// mask_outline.h: the outlines label-truth draws are simple polygons along the mask's pixel borders.
#include <string>
#include <vector>

#include "CppUTest/TestHarness.h"
#include "hybridloc/sim/mask_outline.h"

using namespace hybridloc::sim;

namespace {

struct Image {
  int w, h;
  std::vector<std::uint8_t> m;
  Image(int width, int height) : w(width), h(height), m(static_cast<std::size_t>(width * height), 0) {}
  void fill(int x0, int y0, int x1, int y1, std::uint8_t v = 1) {  // inclusive
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) m[static_cast<std::size_t>(y * w + x)] = v;
  }
  bool at(int x, int y) const { return m[static_cast<std::size_t>(y * w + x)] != 0; }
};

// How many pixels' centres the polygons hold that the mask does not, and the reverse.
void compare(const Image& img, const std::vector<PixelPolygon>& polys, int* extra, int* missing) {
  *extra = *missing = 0;
  for (int y = 0; y < img.h; ++y) {
    for (int x = 0; x < img.w; ++x) {
      bool in = false;
      for (const PixelPolygon& p : polys) in = in || polygon_contains(p, x, y);
      *extra += in && !img.at(x, y) ? 1 : 0;
      *missing += !in && img.at(x, y) ? 1 : 0;
    }
  }
}

}  // namespace

TEST_GROUP(MaskOutline){};

TEST(MaskOutline, ARectangleIsItsFourCornersOnThePixelBorders) {
  Image img(40, 30);
  img.fill(5, 7, 24, 19);
  OutlineStats st;
  const std::vector<PixelPolygon> polys = outline_mask(img.m, img.w, img.h, OutlineOptions{}, &st);
  LONGS_EQUAL(1, polys.size());
  LONGS_EQUAL(4, polys[0].size());
  DOUBLES_EQUAL(4.5, polys[0][0].x_px, 1e-12);
  DOUBLES_EQUAL(6.5, polys[0][0].y_px, 1e-12);
  CHECK_TRUE(polygon_is_simple(polys[0]));
  int extra = 0, missing = 0;
  compare(img, polys, &extra, &missing);
  LONGS_EQUAL(0, extra);
  LONGS_EQUAL(0, missing);
}

TEST(MaskOutline, PartsAreOutlinedApartSpecksSkippedDiagonalTouchesBroken) {
  Image img(60, 40);
  img.fill(2, 2, 20, 20);
  img.fill(21, 21, 40, 35);  // touches the first only at a corner
  img.fill(50, 5, 52, 7);    // 9 px: a speck
  OutlineStats st;
  const std::vector<PixelPolygon> polys = outline_mask(img.m, img.w, img.h, OutlineOptions{}, &st);
  LONGS_EQUAL(2, polys.size());
  LONGS_EQUAL(1, st.specks);
  for (const PixelPolygon& p : polys) CHECK_TRUE(polygon_is_simple(p));
  int extra = 0, missing = 0;
  compare(img, polys, &extra, &missing);
  LONGS_EQUAL(0, extra);
  // The speck, the corner pixel taken out, and a sliver along an edge the notch lets the outline cut.
  CHECK_TEXT(missing <= 20, std::to_string(missing).c_str());
}

TEST(MaskOutline, ADiskIsOutlinedWithinTheToleranceAndAHoleIsFilled) {
  Image img(100, 100);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x)
      img.m[static_cast<std::size_t>(y * 100 + x)] = (x - 50) * (x - 50) + (y - 45) * (y - 45) <= 900;
  img.fill(48, 43, 52, 47, 0);  // a hole
  OutlineStats st;
  const std::vector<PixelPolygon> polys = outline_mask(img.m, img.w, img.h, OutlineOptions{}, &st);
  LONGS_EQUAL(1, polys.size());
  LONGS_EQUAL(1, st.holes);
  CHECK(polys[0].size() >= 8 && polys[0].size() <= 80);
  CHECK_TRUE(polygon_is_simple(polys[0]));
  int extra = 0, missing = 0;
  compare(img, polys, &extra, &missing);
  LONGS_EQUAL(25, extra);                                       // the hole: the outline never leaves the disk
  CHECK_TEXT(missing <= 100, std::to_string(missing).c_str());  // a rim within 1.5 px inside
}

TEST(MaskOutline, ACombStaysSimpleAndWithinTheVertexLimit) {
  Image img(300, 60);
  img.fill(0, 40, 299, 59);
  for (int x = 0; x < 300; x += 4) img.fill(x, 0, x + 1, 39);  // 2 px teeth, 2 px gaps
  OutlineOptions o;
  o.max_vertices = 64;
  const std::vector<PixelPolygon> polys = outline_mask(img.m, img.w, img.h, o);
  LONGS_EQUAL(1, polys.size());
  CHECK(polys[0].size() <= 64);
  CHECK_TRUE(polygon_is_simple(polys[0]));
}

TEST(MaskOutline, SimplicityAndInsideAreChecked) {
  const PixelPolygon bowtie = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  CHECK_FALSE(polygon_is_simple(bowtie));
  const PixelPolygon square = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  CHECK_TRUE(polygon_is_simple(square));
  CHECK_FALSE(polygon_is_simple(PixelPolygon{{0, 0}, {10, 0}, {20, 0}}));
  CHECK_TRUE(polygon_contains(square, 5, 5));
  CHECK_FALSE(polygon_contains(square, 11, 5));
}
