// Picture files (host_sim/src/picture_file.cpp): real data decodes with the right size, a PNG
// round-trips, and every kind of bad file (truncated, a directory, empty, a zero-size header, an
// absurd header, missing) gives false with a message that names the file and the reason.
#include "hybridloc/sim/picture_file.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using hybridloc::sim::Picture;

namespace {

// A char array, not a std::string: CppUTest's leak check sees a global string's heap as a leak.
char g_dir[64];

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

bool contains(const std::string& s, const char* part) {
  return s.find(part) != std::string::npos;
}

Picture gradient(int w, int h) {
  Picture p;
  p.width_px = w;
  p.height_px = h;
  p.gray.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      p.gray[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xff);
  }
  return p;
}

}  // namespace

TEST_GROUP(PictureFile){void setup()
                            override{std::snprintf(g_dir, sizeof g_dir, "/tmp/hybridloc-picture-XXXXXX");
CHECK(mkdtemp(g_dir) != nullptr);
}
void teardown() override {
  const char* names[] = {"a.png", "cut.png", "empty.png", "zero.pgm", "huge.pgm", "zero.png"};
  for (const char* n : names) ::unlink((std::string(g_dir) + "/" + n).c_str());
  ::rmdir(g_dir);
}
}
;

TEST(PictureFile, RealDataDecodesWithItsSize) {
  Picture p;
  std::string error;
  CHECK_TEXT(hybridloc::sim::read_picture(HYBRIDLOC_SHARED_DATA_DIR "/images/graf1.png", &p, &error),
             error.c_str());
  LONGS_EQUAL(800, p.width_px);
  LONGS_EQUAL(640, p.height_px);
  LONGS_EQUAL(800 * 640, p.gray.size());
  CHECK(hybridloc::sim::read_picture(HYBRIDLOC_SHARED_DATA_DIR "/stereo/aloeL.jpg", &p, &error));
  LONGS_EQUAL(1282, p.width_px);
  LONGS_EQUAL(1110, p.height_px);
  CHECK(hybridloc::sim::read_picture(HYBRIDLOC_SHARED_DATA_DIR "/stereo/aloeGT.png", &p, &error));
  LONGS_EQUAL(1282, p.width_px);
}

TEST(PictureFile, PngRoundTrips) {
  const Picture p = gradient(37, 21);
  std::string error;
  CHECK_TEXT(hybridloc::sim::write_png(std::string(g_dir) + "/a.png", p, &error), error.c_str());
  Picture q;
  CHECK_TEXT(hybridloc::sim::read_picture(std::string(g_dir) + "/a.png", &q, &error), error.c_str());
  LONGS_EQUAL(37, q.width_px);
  LONGS_EQUAL(21, q.height_px);
  CHECK(p.gray == q.gray);
}

TEST(PictureFile, TruncatedPngIsRefused) {
  std::string error;
  CHECK(hybridloc::sim::write_png(std::string(g_dir) + "/a.png", gradient(64, 64), &error));
  std::vector<std::uint8_t> bytes = read_bytes(std::string(g_dir) + "/a.png");
  CHECK(bytes.size() > 100);
  bytes.resize(bytes.size() / 2);
  write_bytes(std::string(g_dir) + "/cut.png", bytes);
  Picture q;
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/cut.png", &q, &error));
  CHECK_TEXT(contains(error, "cut.png") && contains(error, "truncated or corrupt"), error.c_str());
  CHECK(q.empty());
}

TEST(PictureFile, ADirectoryIsRefused) {
  Picture q;
  std::string error;
  CHECK(!hybridloc::sim::read_picture(g_dir, &q, &error));
  CHECK_TEXT(contains(error, "is a directory"), error.c_str());
}

TEST(PictureFile, AnEmptyFileIsRefused) {
  write_bytes(std::string(g_dir) + "/empty.png", {});
  Picture q;
  std::string error;
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/empty.png", &q, &error));
  CHECK_TEXT(contains(error, "empty.png: empty file"), error.c_str());
}

TEST(PictureFile, AZeroSizeHeaderIsRefused) {
  const std::string pgm = "P5\n0 0\n255\n";
  write_bytes(std::string(g_dir) + "/zero.pgm", std::vector<std::uint8_t>(pgm.begin(), pgm.end()));
  Picture q;
  std::string error;
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/zero.pgm", &q, &error));
  CHECK_TEXT(contains(error, "zero.pgm: "), error.c_str());
  // A PNG whose IHDR says 0 x 16 px.
  CHECK(hybridloc::sim::write_png(std::string(g_dir) + "/a.png", gradient(16, 16), &error));
  std::vector<std::uint8_t> bytes = read_bytes(std::string(g_dir) + "/a.png");
  // Signature (8) + length (4) + "IHDR" (4), then the big-endian width.
  for (int i = 16; i < 20; ++i) bytes[static_cast<std::size_t>(i)] = 0;
  write_bytes(std::string(g_dir) + "/zero.png", bytes);
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/zero.png", &q, &error));
  CHECK_TEXT(contains(error, "zero.png: "), error.c_str());
  CHECK(q.empty());
}

TEST(PictureFile, AnAbsurdHeaderIsRefusedBeforeDecoding) {
  const std::string pgm = "P5\n20000 20000\n255\n";
  write_bytes(std::string(g_dir) + "/huge.pgm", std::vector<std::uint8_t>(pgm.begin(), pgm.end()));
  Picture q;
  std::string error;
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/huge.pgm", &q, &error));
  CHECK_TEXT(contains(error, "over the limit"), error.c_str());
}

TEST(PictureFile, AMissingFileIsRefused) {
  Picture q;
  std::string error;
  CHECK(!hybridloc::sim::read_picture(std::string(g_dir) + "/none.png", &q, &error));
  CHECK_TEXT(contains(error, "none.png: No such file"), error.c_str());
}

TEST(PictureFile, WritingAnEmptyPictureFails) {
  std::string error;
  CHECK(!hybridloc::sim::write_png(std::string(g_dir) + "/a.png", Picture(), &error));
  CHECK_TEXT(contains(error, "empty"), error.c_str());
}
