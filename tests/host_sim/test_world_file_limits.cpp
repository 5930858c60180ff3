// The world reader refuses, at the record, what the localizer cannot hold and what is not a
// plain decimal number, and gives short messages for directories, unreadable files and
// over-long fields.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "hybridloc/sim/world.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc::sim;

namespace {

const char* const kHeader = "world limits 10000 5000\n";

std::string parse_error(const std::string& body) {
  World w;
  std::string error;
  if (parse_world(std::string(kHeader) + body, "limits.world", &w, &error)) return "";
  return error;
}

std::string square_node(const std::string& name) {
  return "node " + name + " 500 500 0 region 0 0 1000 0 1000 1000 0 1000\n";
}

// A region polygon of `n` vertices on a circle of 1 m around (2000, 2000).
std::string node_with_region_vertices(int n) {
  std::string line = "node round 2000 2000 0 region";
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / n;
    line += " " + std::to_string(2000.0 + 1000.0 * std::cos(a)) + " " +
            std::to_string(2000.0 + 1000.0 * std::sin(a));
  }
  return line + "\n";
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string(name) + std::to_string(::getpid()))).string();
}

}  // namespace

TEST_GROUP(WorldFileLimits){};

TEST(WorldFileLimits, A17thNodeIsRefusedAtItsLineNamingTheLimitOf16) {
  std::string body;
  for (int i = 0; i < 16; ++i) body += square_node("n" + std::to_string(i));
  STRCMP_EQUAL("", parse_error(body).c_str());  // 16 fit
  const std::string error = parse_error(body + square_node("n16"));
  STRCMP_CONTAINS("limits.world:18: node 'n16'", error.c_str());
  STRCMP_CONTAINS("at most 16 nodes (algo::kMaxNodes)", error.c_str());
}

TEST(WorldFileLimits, ARegionOf65VerticesIsRefusedNamingTheLimitOf64) {
  STRCMP_EQUAL("", parse_error(node_with_region_vertices(64)).c_str());
  const std::string error = parse_error(node_with_region_vertices(65));
  STRCMP_CONTAINS("limits.world:2: node 'round': region has 65 vertices", error.c_str());
  STRCMP_CONTAINS("at most 64 (algo::kMaxRegionVertices)", error.c_str());
}

TEST(WorldFileLimits, A3600BeamLaserIsRefusedNamingTheScanCapacity) {
  const std::string error = parse_error("laser 0 0 0 300 224.9375 0.0625 8000 10 0.01\n");  // 3600 beams
  STRCMP_CONTAINS("limits.world:2: laser: 3600 beams", error.c_str());
  STRCMP_CONTAINS("at most 1440 points (algo::kMaxScanPoints)", error.c_str());
}

TEST(WorldFileLimits, LasersThatFitAloneButNotTogetherAreRefusedAtTheLaserThatOverflows) {
  const std::string laser = "laser 0 0 0 300 180 0.25 8000 10 0.01\n";  // 721 beams
  STRCMP_EQUAL("", parse_error(laser).c_str());
  const std::string error = parse_error(laser + laser);
  STRCMP_CONTAINS("limits.world:3: laser: 721 beams", error.c_str());
  STRCMP_CONTAINS("1442 over all lasers", error.c_str());
}

TEST(WorldFileLimits, HexadecimalNumbersAreNotReadAsDecimal) {
  const std::string error = parse_error("person 0x2710 100 200\n");
  STRCMP_CONTAINS("limits.world:2: X_MM: '0x2710' is not a number", error.c_str());
  STRCMP_CONTAINS("is not an integer", parse_error("object A panel 0 0 0 0 100 20 100 0x10 1\n").c_str());
  STRCMP_CONTAINS("is not a number", parse_error("person 1e 100 200\n").c_str());
  STRCMP_CONTAINS("is not a number", parse_error("person . 100 200\n").c_str());
  STRCMP_CONTAINS("is not a number", parse_error("camera hfov_deg=0x3c\n").c_str());
  STRCMP_EQUAL("", parse_error("person +1.5e3 -.5 2.\n").c_str());  // the decimal forms still read
}

TEST(WorldFileLimits, ANulByteInsideANumberIsRefusedNotReadAs10000) {
  const std::string text = std::string(kHeader) + "person 10000" + std::string(1, '\0') + "99 100 200\n";
  World w;
  std::string error;
  CHECK_FALSE(parse_world(text, "nul.world", &w, &error));
  STRCMP_EQUAL("nul.world:2: byte 0x00 at column 13 is not text", error.c_str());
}

TEST(WorldFileLimits, AnOverLongFieldGetsAShortMessageNotAnEcho) {
  const std::string token(5 * 1024 * 1024, 'x');
  const std::string error = parse_error("obstacle " + token + " 100 0 0 1 0 1 1\n");
  STRCMP_EQUAL("limits.world:2: field 2 is 5242880 bytes long; a field is at most 64 bytes", error.c_str());
}

TEST(WorldFileLimits, ADirectoryIsReportedAsADirectory) {
  const std::string dir = temp_path("hybridloc_world_dir_");
  std::filesystem::create_directories(dir);
  World w;
  std::string error;
  CHECK_FALSE(load_world(dir, &w, &error));
  STRCMP_EQUAL((dir + ": is a directory, not a world file").c_str(), error.c_str());
  std::filesystem::remove_all(dir);
}

TEST(WorldFileLimits, AnUnreadableFileSaysWhy) {
  World w;
  std::string error;
  CHECK_FALSE(load_world("/nonexistent/x.world", &w, &error));
  STRCMP_EQUAL("/nonexistent/x.world: cannot open file: No such file or directory", error.c_str());
  // Opened but not readable as a file (EIO from the kernel for an unmapped address).
  CHECK_FALSE(load_world("/proc/self/mem", &w, &error));
  STRCMP_CONTAINS("/proc/self/mem: cannot read file: ", error.c_str());
}

TEST(WorldFileLimits, AnEmptyFileHasNoWorldRecord) {
  const std::string path = temp_path("hybridloc_world_empty_");
  { std::ofstream f(path); }
  World w;
  std::string error;
  CHECK_FALSE(load_world(path, &w, &error));
  STRCMP_CONTAINS("end of file without a 'world' record", error.c_str());
  std::filesystem::remove(path);
}
