// The firmware's one reader of its input files (firmware/app/regular_file.h): regular files only,
// refused by name without blocking, and never more than the buffer holds.
#include "regular_file.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc::firmware;

namespace {
char g_dir[64];
char g_buf[64];
char g_error[256];
}  // namespace

TEST_GROUP(RegularFile){void setup()
                            override{std::snprintf(g_dir, sizeof g_dir, "/tmp/hybridloc-regular-XXXXXX");
CHECK(mkdtemp(g_dir) != nullptr);
}
void teardown() override {
  rmdir(g_dir);
}
}
;

TEST(RegularFile, AFifoADirectoryAndADeviceAreRefusedByNameWithoutBlocking) {
  const std::string fifo = std::string(g_dir) + "/map.fifo";
  CHECK(mkfifo(fifo.c_str(), 0600) == 0);
  LONGS_EQUAL(0, read_regular_file("map file", fifo.c_str(), g_buf, sizeof g_buf, g_error, sizeof g_error));
  STRCMP_EQUAL(("map file " + fifo + ": a FIFO, not a regular file").c_str(), g_error);
  unlink(fifo.c_str());
  LONGS_EQUAL(0, read_regular_file("config", g_dir, g_buf, sizeof g_buf, g_error, sizeof g_error));
  STRCMP_EQUAL((std::string("config ") + g_dir + ": a directory, not a regular file").c_str(), g_error);
  LONGS_EQUAL(
      0, read_regular_file("stereo calibration", "/dev/zero", g_buf, sizeof g_buf, g_error, sizeof g_error));
  STRCMP_EQUAL("stereo calibration /dev/zero: a character device, not a regular file", g_error);
  LONGS_EQUAL(0,
              read_regular_file("map file", "/nonexistent/x", g_buf, sizeof g_buf, g_error, sizeof g_error));
  STRCMP_EQUAL("map file /nonexistent/x: No such file or directory", g_error);
}

TEST(RegularFile, ARegularFileIsReadWholeAndOneTooLargeIsRefusedWithItsSize) {
  const std::string path = std::string(g_dir) + "/robot.conf";
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("pan_node = 5\n", f);
  std::fclose(f);
  LONGS_EQUAL(13, read_regular_file("config", path.c_str(), g_buf, sizeof g_buf, g_error, sizeof g_error));
  STRCMP_EQUAL("", g_error);
  CHECK(std::memcmp(g_buf, "pan_node = 5\n", 13) == 0);
  LONGS_EQUAL(0, read_regular_file("config", path.c_str(), g_buf, 12, g_error, sizeof g_error));
  STRCMP_EQUAL(("config " + path + ": 13 bytes, more than the 12 this firmware holds").c_str(), g_error);
  // Exactly the capacity fits.
  LONGS_EQUAL(13, read_regular_file("config", path.c_str(), g_buf, 13, g_error, sizeof g_error));
  unlink(path.c_str());
}
