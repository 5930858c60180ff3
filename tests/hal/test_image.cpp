#include "hybridloc/hal/image.h"

#include <cstring>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

StereoFrame<8, 4> g_frame;
GrayImage<8, 4> g_left;
GrayImage<8, 4> g_right;
std::uint8_t g_yuyv[4 * 40];

Span<const std::uint8_t> bytes_of(const char* text) {
  return Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text), std::strlen(text));
}

}  // namespace

TEST_GROUP(CameraImage){};

TEST(CameraImage, SplitsYuyvSideBySideIntoGrayEyes) {
  // Frame 4 x 2 (two eyes of 2 x 2), rows padded to 10 bytes.
  const std::uint8_t yuyv[] = {
      10, 1, 11, 2, 20, 3, 21, 4, 0xEE, 0xEE,  // row 0: left 10 11, right 20 21
      12, 1, 13, 2, 22, 3, 23, 4,              // row 1 (the last row needs no padding)
  };
  CHECK(ok(split_side_by_side_yuyv(Span<const std::uint8_t>(yuyv, sizeof(yuyv)), 4, 2, 10, g_frame)));
  LONGS_EQUAL(2, g_frame.left().width_px());
  LONGS_EQUAL(2, g_frame.right().height_px());
  LONGS_EQUAL(10, g_frame.left().at(0, 0));
  LONGS_EQUAL(11, g_frame.left().at(1, 0));
  LONGS_EQUAL(13, g_frame.left().at(1, 1));
  LONGS_EQUAL(20, g_frame.right().at(0, 0));
  LONGS_EQUAL(23, g_frame.right().at(1, 1));
}

TEST(CameraImage, SplitRejectsShortOddAndOversizedFrames) {
  const std::uint8_t yuyv[16] = {};
  LONGS_EQUAL(
      static_cast<int>(Status::kProtocolError),
      static_cast<int>(split_side_by_side_yuyv(Span<const std::uint8_t>(yuyv, 15), 4, 2, 8, g_frame)));
  LONGS_EQUAL(
      static_cast<int>(Status::kInvalidArgument),
      static_cast<int>(split_side_by_side_yuyv(Span<const std::uint8_t>(yuyv, 16), 3, 2, 8, g_frame)));
  LONGS_EQUAL(
      static_cast<int>(Status::kInvalidArgument),
      static_cast<int>(split_side_by_side_yuyv(Span<const std::uint8_t>(yuyv, 16), 4, 2, 6, g_frame)));
  // 2 x (10 x 1) eyes do not fit an 8 x 4 = 32 px frame? They do; 2 x (20 x 2) do not.
  static std::uint8_t big[80 * 2];
  LONGS_EQUAL(static_cast<int>(Status::kBufferTooSmall),
              static_cast<int>(
                  split_side_by_side_yuyv(Span<const std::uint8_t>(big, sizeof(big)), 40, 2, 80, g_frame)));
}

TEST(CameraImage, PackThenSplitRoundTrips) {
  CHECK(ok(g_left.set_size(6, 3)));
  CHECK(ok(g_right.set_size(6, 3)));
  for (std::uint32_t y = 0; y < 3; ++y) {
    for (std::uint32_t x = 0; x < 6; ++x) {
      g_left.at(x, y) = static_cast<std::uint8_t>(x + 10 * y);
      g_right.at(x, y) = static_cast<std::uint8_t>(200 - x - 10 * y);
    }
  }
  CHECK(ok(pack_side_by_side_yuyv(g_left, g_right, 40, Span<std::uint8_t>(g_yuyv, sizeof(g_yuyv)))));
  LONGS_EQUAL(128, g_yuyv[1]);
  CHECK(ok(split_side_by_side_yuyv(Span<const std::uint8_t>(g_yuyv, 120), 12, 3, 40, g_frame)));
  for (std::uint32_t y = 0; y < 3; ++y) {
    for (std::uint32_t x = 0; x < 6; ++x) {
      LONGS_EQUAL(g_left.at(x, y), g_frame.left().at(x, y));
      LONGS_EQUAL(g_right.at(x, y), g_frame.right().at(x, y));
    }
  }
  LONGS_EQUAL(static_cast<int>(Status::kBufferTooSmall),
              static_cast<int>(pack_side_by_side_yuyv(g_left, g_right, 40, Span<std::uint8_t>(g_yuyv, 100))));
}

TEST(CameraImage, SplitsGraySideBySide) {
  GrayImage<8, 4> both;
  CHECK(ok(both.set_size(4, 1)));
  both.at(0, 0) = 1;
  both.at(1, 0) = 2;
  both.at(2, 0) = 3;
  both.at(3, 0) = 4;
  CHECK(ok(split_side_by_side_gray(both, g_frame)));
  LONGS_EQUAL(2, g_frame.left().width_px());
  LONGS_EQUAL(2, g_frame.left().at(1, 0));
  LONGS_EQUAL(3, g_frame.right().at(0, 0));
  CHECK(ok(both.set_size(3, 1)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidArgument),
              static_cast<int>(split_side_by_side_gray(both, g_frame)));
}

TEST(CameraImage, SetSizeRefusesMoreThanTheCapacity) {
  GrayImage<4, 4> img;
  LONGS_EQUAL(static_cast<int>(Status::kBufferTooSmall), static_cast<int>(img.set_size(5, 4)));
  LONGS_EQUAL(0, img.width_px());
  CHECK(ok(img.set_size(2, 8)));
  LONGS_EQUAL(16, img.size_px());
}

TEST(CameraImage, ParsesPgmHeaderWithComments) {
  PgmHeader h;
  const char* msg = nullptr;
  const char* text = "P5\n# made by a test\n12 3\n# another\n255\nxyz";
  CHECK(ok(parse_pgm_header(bytes_of(text), &h, &msg)));
  LONGS_EQUAL(12, h.width_px);
  LONGS_EQUAL(3, h.height_px);
  LONGS_EQUAL(255, h.maxval);
  LONGS_EQUAL(std::strlen(text) - 3, h.data_offset);
}

TEST(CameraImage, RejectsMalformedPgmHeadersWithAReason) {
  PgmHeader h;
  const char* msg = nullptr;
  const char* bad[] = {"P2\n4 4\n255\n", "P5\n4\n", "P5\n4 4\n65535\n",      "P5\n0 4\n255\n", "P5\n4 4\n255",
                       "P5 x 4 255 ",    "",        "P5\n99999999 4\n255\n", "P5\n4 4 0\n"};
  for (const char* text : bad) {
    msg = nullptr;
    LONGS_EQUAL_TEXT(static_cast<int>(Status::kParseError),
                     static_cast<int>(parse_pgm_header(bytes_of(text), &h, &msg)), text);
    CHECK(msg != nullptr);
    CHECK(std::strlen(msg) > 3);
  }
}

TEST(CameraImage, EncodesAPgmHeaderThatParsesBack) {
  char buf[32];
  std::size_t n = 0;
  CHECK(ok(encode_pgm_header(640, 480, Span<char>(buf, sizeof(buf)), &n)));
  STRCMP_EQUAL("P5\n640 480\n255\n", buf);
  PgmHeader h;
  CHECK(ok(parse_pgm_header(Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(buf), n), &h,
                            nullptr)));
  LONGS_EQUAL(640, h.width_px);
  LONGS_EQUAL(n, h.data_offset);
  LONGS_EQUAL(static_cast<int>(Status::kBufferTooSmall),
              static_cast<int>(encode_pgm_header(640, 480, Span<char>(buf, 8), &n)));
}
