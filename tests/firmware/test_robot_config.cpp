// The robot board's configuration file: defaults, every kind of key, and refusals with their line.
#include "hybridloc/firmware/robot_config.h"

#include <cstring>
#include <string>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {
RobotConfig g_cfg;
ConfigError g_err;

Status parse(const std::string& s) {
  g_cfg = RobotConfig();
  g_err = ConfigError();
  return parse_robot_config(Span<const char>(s.data(), s.size()), &g_cfg, &g_err);
}
}  // namespace

TEST_GROUP(RobotConfig){};

TEST(RobotConfig, AnEmptyFileGivesTheDefaults) {
  CHECK(parse("# nothing but a comment\n\n") == Status::kOk);
  STRCMP_EQUAL("can0", g_cfg.can_interface);
  LONGS_EQUAL(5, g_cfg.pan_node);
  STRCMP_EQUAL("/dev/ttyUSB1", g_cfg.laser_back);
  DOUBLES_EQUAL(180.0, g_cfg.laser_back_mount.theta_deg, 0.0);
  LONGS_EQUAL(8, g_cfg.directions);
}

TEST(RobotConfig, EveryKindOfValueIsRead) {
  CHECK(parse("can_interface = can1\n"
              "  pan_node=12   # the pan drive\n"
              "tilt_node = 13\r\n"
              "pan_counts_per_rad = -20000.5\n"
              "laser_front = /dev/serial/by-id/usb-SICK_front\n"
              "laser_front_mount = 210 -5.5 1.25\n"
              "laser_baud = 38400\n"
              "camera_width_px = 1344\n"
              "directions = 6\n"
              "tilt_deg = -10") == Status::kOk);
  STRCMP_EQUAL("can1", g_cfg.can_interface);
  LONGS_EQUAL(12, g_cfg.pan_node);
  LONGS_EQUAL(13, g_cfg.tilt_node);
  DOUBLES_EQUAL(-20000.5, g_cfg.pan_counts_per_rad, 0.0);
  STRCMP_EQUAL("/dev/serial/by-id/usb-SICK_front", g_cfg.laser_front);
  DOUBLES_EQUAL(210.0, g_cfg.laser_front_mount.x_mm, 0.0);
  DOUBLES_EQUAL(-5.5, g_cfg.laser_front_mount.y_mm, 0.0);
  DOUBLES_EQUAL(1.25, g_cfg.laser_front_mount.theta_deg, 0.0);
  LONGS_EQUAL(38400, g_cfg.laser_baud);
  LONGS_EQUAL(1344, g_cfg.camera_width_px);
  LONGS_EQUAL(6, g_cfg.directions);
  DOUBLES_EQUAL(-10.0, g_cfg.tilt_deg, 0.0);
}

TEST(RobotConfig, MistakesAreRefusedWithTheirLine) {
  struct Case {
    const char* text;
    const char* reason;
    std::uint32_t line;
  };
  const Case cases[] = {
      {"pan_node = 5\ncolour = red\n", "unknown key", 2},
      {"pan_node = 5\npan_node = 6\n", "key given twice", 2},
      {"pan_node\n", "expected key = value", 1},
      {"pan_node = 0x10\n", "not a number", 1},
      {"pan_node = 5 6\n", "not a number", 1},
      {"pan_node = 128\n", "a CANopen node id is 1 to 127", 1},
      {"pan_node = 5.5\n", "not a whole number", 1},
      {"laser_baud = 1e300\n", "the LMS2xx speaks 9600, 19200, 38400 or 500000 baud", 1},
      {"tilt_deg = nan\n", "not a number", 1},
      {"laser_front_mount = 1 2\n", "a mount is three numbers: x_mm y_mm theta_deg", 1},
      {"laser_front_mount = 1 2 3 4\n", "a mount is three numbers: x_mm y_mm theta_deg", 1},
      {"laser_front_mount = 9000 0 0\n", "mount out of range (|x|, |y| <= 5000 mm, |theta| <= 360 deg)", 1},
      {"camera = /dev/video0 /dev/video1\n", "a path is one token", 1},
      {"pan_min_deg = 10\npan_max_deg = 5\n", "a minimum angle is not below its maximum", 0},
      {"tilt_node = 5\n", "pan_node and tilt_node are the same", 0},
      {"camera_width_px = 641\n", "camera_width_px must be even (two eyes)", 0},
  };
  for (const Case& c : cases) {
    CHECK_TEXT(parse(c.text) == Status::kParseError, c.text);
    STRCMP_EQUAL_TEXT(c.reason, g_err.reason, c.text);
    LONGS_EQUAL_TEXT(c.line, g_err.line, c.text);
  }
  CHECK(parse("camera = /" + std::string(kConfigPathCapacity, 'a') + "\n") == Status::kCapacityExceeded);
  CHECK(parse(std::string("pan_node = 5\0\n", 14)) == Status::kParseError);
  STRCMP_EQUAL("NUL byte in the line", g_err.reason);
  CHECK(parse(std::string(kConfigMaxBytes + 1, '#')) == Status::kCapacityExceeded);
}

// Issue 23 item 6: a value the devices do not support is refused when the file is read, with its line,
// the key and the value (not later as "invalid argument" from both lasers).
TEST(RobotConfig, ABaudRateTheLaserDoesNotSpeakIsRefusedWithItsLine) {
  const std::string text =
      "# robot.conf\ncan_interface = can0\npan_node = 5\ntilt_node = 6\n\nlaser_front = /dev/ttyUSB0\n"
      "laser_baud = 12345\n";
  CHECK(parse(text) == Status::kParseError);
  LONGS_EQUAL(7, g_err.line);
  STRCMP_EQUAL("line 7: laser_baud 12345: the LMS2xx speaks 9600, 19200, 38400 or 500000 baud",
               g_err.message);
  for (const char* baud : {"9600", "19200", "38400", "500000"}) {
    CHECK_TEXT(parse(std::string("laser_baud = ") + baud + "\n") == Status::kOk, baud);
  }
  CHECK(parse("laser_baud = 57600\n") == Status::kParseError);
  // The other keys' ranges are what the devices take, named likewise.
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"pan_node = 0\n", "line 1: pan_node 0: a CANopen node id is 1 to 127"},
      {"\ntilt_counts_per_rad = 4e8\n",
       "line 2: tilt_counts_per_rad 4e8: over 341782637 counts per radian overflows the drive's 32-bit "
       "position "
       "at 360 deg"},
      {"camera_width_px = 5120\n",
       "line 1: camera_width_px 5120: the side-by-side frame is 4 to 2560 px wide (two eyes of at most 1280 "
       "px)"},
      {"camera_height_px = 1080\n", "line 1: camera_height_px 1080: the frame is 1 to 720 px high"},
      {"directions = 17\n", "line 1: directions 17: a sweep has 1 to 16 directions"},
      {"tilt_min_deg = -10\ntilt_deg = -20\n",
       "line 2: tilt_deg -20: the views' tilt is outside tilt_min_deg .. tilt_max_deg"},
      {"pan_node = 5\ncolour = red\n", "line 2: unknown key"},
      {"tilt_node = 5\n", "pan_node and tilt_node are the same"},
  };
  for (const Case& c : cases) {
    CHECK_TEXT(parse(c.text) == Status::kParseError, c.text);
    STRCMP_EQUAL_TEXT(c.message, g_err.message, c.text);
  }
}
