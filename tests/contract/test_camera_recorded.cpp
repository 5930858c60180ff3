// RecordedStereoCamera details beyond the shared contract: list and file errors, loop, maxval.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/recorded_stereo_camera.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

StereoFrame<16, 8> g_frame;

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

std::string pgm(unsigned w, unsigned h, unsigned maxval, unsigned char value) {
  return "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n" + std::to_string(maxval) + "\n" +
         std::string(static_cast<std::size_t>(w) * h, static_cast<char>(value));
}

}  // namespace

TEST_GROUP(RecordedStereoCamera) {
  std::string dir;
  ManualClock clock{42};
  std::unique_ptr<RecordedStereoCamera> camera;
  void setup() override {
    char tmpl[] = "/tmp/hybridloc_rec_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    dir = tmpl;
  }
  void teardown() override {
    camera.reset();
    std::filesystem::remove_all(dir);
    dir = std::string();
  }
  void open_list(const std::string& list_text, bool loop = false) {
    write_file(dir + "/list.txt", list_text);
    RecordedCameraConfig rc;
    const std::string path = dir + "/list.txt";
    rc.frame_list_path = path.c_str();
    rc.loop = loop;
    camera = std::make_unique<RecordedStereoCamera>(clock, rc);
  }
};

TEST(RecordedStereoCamera, MissingFrameListIsDeviceUnavailable) {
  RecordedCameraConfig rc;
  const std::string path = dir + "/nope.txt";
  rc.frame_list_path = path.c_str();
  RecordedStereoCamera cam(clock, rc);
  STATUS_EQUAL(Status::kDeviceUnavailable, cam.start());
  CHECK(std::string(cam.last_message()).find("nope.txt") != std::string::npos);
}

TEST(RecordedStereoCamera, MalformedOrEmptyListIsRefused) {
  open_list("a.pgm b.pgm c.pgm\n");
  STATUS_EQUAL(Status::kParseError, camera->start());
  open_list("# nothing\n\n");
  STATUS_EQUAL(Status::kEmptyInput, camera->start());
}

TEST(RecordedStereoCamera, MalformedFileGivesParseErrorNamingItThenGoesOn) {
  write_file(dir + "/bad.pgm", "P6\n4 4\n255\n0123456789abcdef");
  write_file(dir + "/good.pgm", pgm(8, 2, 255, 77));
  open_list("bad.pgm\ngood.pgm\n");
  STATUS_EQUAL(Status::kOk, camera->start());
  LONGS_EQUAL(2, camera->frame_count());
  STATUS_EQUAL(Status::kParseError, camera->capture(g_frame, 0));
  CHECK(std::string(camera->last_message()).find("bad.pgm") != std::string::npos);
  LONGS_EQUAL(1, camera->counters().parse_errors);
  STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 0));
  LONGS_EQUAL(4, g_frame.left().width_px());
  LONGS_EQUAL(77, g_frame.right().at(3, 1));
  LONGS_EQUAL(42, g_frame.stamp_us);
  LONGS_EQUAL(0, g_frame.sequence);
}

TEST(RecordedStereoCamera, PairOfDifferentSizesIsAParseError) {
  write_file(dir + "/l.pgm", pgm(4, 2, 255, 1));
  write_file(dir + "/r.pgm", pgm(4, 3, 255, 1));
  open_list("l.pgm r.pgm\n");
  STATUS_EQUAL(Status::kOk, camera->start());
  STATUS_EQUAL(Status::kParseError, camera->capture(g_frame, 0));
  CHECK(std::string(camera->last_message()).find("differs") != std::string::npos);
}

TEST(RecordedStereoCamera, LoopsWhenAskedAndScalesMaxval) {
  write_file(dir + "/l.pgm", pgm(4, 2, 15, 15));
  write_file(dir + "/r.pgm", pgm(4, 2, 15, 5));
  open_list("l.pgm " + dir + "/r.pgm\n", true);  // a relative and an absolute path
  STATUS_EQUAL(Status::kOk, camera->start());
  for (std::uint32_t i = 0; i < 3; ++i) {
    STATUS_EQUAL(Status::kOk, camera->capture(g_frame, 0));
    LONGS_EQUAL(i, g_frame.sequence);
    LONGS_EQUAL(255, g_frame.left().at(0, 0));
    LONGS_EQUAL(85, g_frame.right().at(3, 1));
  }
}
