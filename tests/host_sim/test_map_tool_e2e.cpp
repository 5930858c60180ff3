// End to end: runs the built hybridloc-map binary (build, check, info --json, draw,
// export-grid) on the built-in home and on damaged copies of its image, and checks
// exit codes, named reasons, the JSON contents and the occupancy grid's cells.
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;

namespace {

using Run = hybridloc::test::ToolRun;

Run run_map(const std::string& args) {
#ifdef HYBRIDLOC_MAP_BINARY
  return hybridloc::test::run_tool(HYBRIDLOC_MAP_BINARY, args);
#else
  (void)args;
  FAIL("HYBRIDLOC_MAP_BINARY is not defined: the end-to-end test cannot find hybridloc-map");
  return Run();
#endif
}

bool has(const Run& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

// A scratch directory for this test binary's run, and home.map built once in it. Plain
// buffers: a static std::string made inside a test would count as a leak.
std::string dir() {
  static char d[64] = {};
  if (d[0] == '\0') {
    char tmpl[] = "/tmp/hybridloc_map_e2e_XXXXXX";
    const char* made = mkdtemp(tmpl);
    std::snprintf(d, sizeof d, "%s", made != nullptr ? made : "/tmp");
  }
  return d;
}
std::string home_map() {
  static bool built = false;
  const std::string path = dir() + "/home.map";
  if (!built) {
    const Run r = run_map("build --builtin home --out " + path);
    CHECK_TEXT(r.exit_code == 0, r.output.c_str());
    CHECK_TEXT(has(r, "wrote " + path + ": world 'home', rendered camera, 5 nodes"), r.output.c_str());
    built = true;
  }
  return path;
}

// The same home recorded with the feature-level camera (what the in-process builder makes by default).
std::string features_map() {
  static bool built = false;
  const std::string path = dir() + "/features.map";
  if (!built) {
    const Run r = run_map("build --builtin home --camera features --out " + path);
    CHECK_TEXT(r.exit_code == 0, r.output.c_str());
    built = true;
  }
  return path;
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void write_all(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The exported grid: PGM cells and the YAML's resolution and origin.
struct GridFile {
  int width = 0, height = 0;
  std::vector<unsigned char> cells;  // PGM order: top row (highest y) first
  double resolution_m = 0.0, origin_x_m = 0.0, origin_y_m = 0.0;
  // The cell value at map-frame point (x, y) in metres; -1 outside.
  int at(double x_m, double y_m) const {
    const int ix = static_cast<int>(std::floor((x_m - origin_x_m) / resolution_m));
    const int iy = static_cast<int>(std::floor((y_m - origin_y_m) / resolution_m));
    if (ix < 0 || iy < 0 || ix >= width || iy >= height) return -1;
    return cells[static_cast<std::size_t>((height - 1 - iy) * width + ix)];
  }
};

bool read_grid(const std::string& prefix, GridFile* g, std::string* header) {
  const std::vector<char> pgm = read_all(prefix + ".pgm");
  std::istringstream in(std::string(pgm.begin(), pgm.end()));
  std::string magic, comment;
  int maxval = 0;
  std::getline(in, magic);
  std::getline(in, comment);
  in >> g->width >> g->height >> maxval;
  in.get();  // the single whitespace before the pixels
  *header = magic + "|" + comment + "|" + std::to_string(g->width) + "x" + std::to_string(g->height) + "|" +
            std::to_string(maxval);
  const std::size_t start = static_cast<std::size_t>(in.tellg());
  g->cells.assign(pgm.begin() + static_cast<long>(start), pgm.end());
  std::ifstream yaml(prefix + ".yaml");
  std::string line;
  while (std::getline(yaml, line)) {
    if (line.rfind("resolution: ", 0) == 0) g->resolution_m = std::stod(line.substr(12));
    if (line.rfind("origin: [", 0) == 0) {
      std::sscanf(line.c_str(), "origin: [%lf, %lf", &g->origin_x_m, &g->origin_y_m);
    }
  }
  return magic == "P5" && maxval == 255 && g->cells.size() == static_cast<std::size_t>(g->width) * g->height;
}

bool any_occupied(const GridFile& g, double xa, double ya, double xb, double yb) {
  const int steps = 20;
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    if (g.at(xa + t * (xb - xa), ya + t * (yb - ya)) == 0) return true;
  }
  return false;
}

algo::Map g_map;  // the builder's map in this process, to compare with the binary's report

}  // namespace

TEST_GROUP(MapToolEndToEnd){};

TEST(MapToolEndToEnd, BuildsTheHomeAndChecksIt) {
  const Run check = run_map("check " + home_map());
  CHECK_EQUAL(0, check.exit_code);
  CHECK_TEXT(has(check, "ok, format version 1"), check.output.c_str());
  CHECK_TEXT(has(check, "5 nodes"), check.output.c_str());
  CHECK_TEXT(has(check, std::to_string(read_all(home_map()).size()) + " bytes"), check.output.c_str());
}

TEST(MapToolEndToEnd, TruncatedCopyIsRefusedWithItsReason) {
  std::vector<char> bytes = read_all(home_map());
  const std::size_t full = bytes.size();
  bytes.resize(full - 1000);
  write_all(dir() + "/truncated.map", bytes);
  const Run r = run_map("check " + dir() + "/truncated.map");
  CHECK_EQUAL(3, r.exit_code);
  CHECK_TEXT(has(r, "invalid map image: truncated file: " + std::to_string(full - 1000) +
                        " bytes, the header says " + std::to_string(full)),
             r.output.c_str());
}

TEST(MapToolEndToEnd, FlippedByteIsRefusedWithItsReason) {
  std::vector<char> bytes = read_all(home_map());
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);  // inside the features
  write_all(dir() + "/flipped.map", bytes);
  const Run r = run_map("check " + dir() + "/flipped.map");
  CHECK_EQUAL(3, r.exit_code);
  CHECK_TEXT(has(r, "section 'features' CRC mismatch"), r.output.c_str());
}

TEST(MapToolEndToEnd, WrongVersionIsRefusedWithItsReason) {
  std::vector<char> bytes = read_all(home_map());
  bytes[8] = 2;
  write_all(dir() + "/v2.map", bytes);
  const Run r = run_map("check " + dir() + "/v2.map");
  CHECK_EQUAL(3, r.exit_code);
  CHECK_TEXT(has(r, "format version 2, this build reads 1"), r.output.c_str());
}

TEST(MapToolEndToEnd, UsageAndFileErrorsHaveTheirExitCodes) {
  CHECK_EQUAL(1, run_map("").exit_code);
  CHECK_EQUAL(1, run_map("frobnicate").exit_code);
  CHECK_EQUAL(1, run_map("build --builtin home").exit_code);  // no --out
  CHECK_EQUAL(1, run_map("build --builtin castle --out " + dir() + "/x.map").exit_code);
  const Run missing = run_map("check " + dir() + "/no-such.map");
  CHECK_EQUAL(2, missing.exit_code);
  CHECK_TEXT(has(missing, "cannot open"), missing.output.c_str());
  const Run world = run_map("build --world " + dir() + "/no-such.world --out " + dir() + "/x.map");
  CHECK_EQUAL(2, world.exit_code);
}

TEST(MapToolEndToEnd, InfoJsonListsTheNodesWithTheirPosesAndTheCounts) {
  const sim::Simulator home(sim::builtin_home());
  CHECK(sim::build_map(home, sim::MapBuildOptions{}, &g_map) == Status::kOk);
  const Run r = run_map("info " + features_map() + " --json");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, "\"format_version\": 1"), r.output.c_str());
  CHECK_TEXT(has(r, "\"bytes\": " + std::to_string(read_all(features_map()).size())), r.output.c_str());
  CHECK_TEXT(has(r, "\"node_count\": 5"), r.output.c_str());
  CHECK_TEXT(has(r, "\"object_count\": " + std::to_string(g_map.object_count())), r.output.c_str());
  CHECK_TEXT(has(r, "\"feature_count\": " + std::to_string(g_map.features().size())), r.output.c_str());
  CHECK_TEXT(has(r, "\"edge_count\": " + std::to_string(g_map.edges().size())), r.output.c_str());
  // The home's node points (host_sim/src/home_world.cpp): the first where the mapper put it on the
  // floor plan, the others by scan matching, within 45 mm (test_map_from_recording.cpp).
  CHECK_TEXT(has(r,
                 "\"name\": \"bedroom1\", \"pose\": {\"x_mm\": 1400.000, \"y_mm\": 3400.000, \"theta_deg\": "
                 "90.0000}"),
             r.output.c_str());
  for (std::size_t i = 0; i < g_map.node_count(); ++i) {
    const algo::Pose2& p = g_map.node(i).pose_in_map;
    char pose[160];
    std::snprintf(pose, sizeof pose, "\"name\": \"%s\", \"pose\": {\"x_mm\": %.3f, \"y_mm\": %.3f",
                  g_map.node(i).name.text, p.x_mm, p.y_mm);
    CHECK_TEXT(has(r, pose), r.output.c_str());
  }
  CHECK_TEXT(has(r, "\"id\": \"FEAT\", \"name\": \"features\""), r.output.c_str());
  CHECK_TEXT(has(r, "\"built_for\": {\"descriptor_dim\": 36, \"nodes\": 16"), r.output.c_str());
}

TEST(MapToolEndToEnd, DrawWritesAnSvgWithTheNodeNames) {
  const std::string svg = dir() + "/home.svg";
  const Run r = run_map("draw " + home_map() + " --svg " + svg);
  CHECK_EQUAL(0, r.exit_code);
  const std::vector<char> bytes = read_all(svg);
  const std::string text(bytes.begin(), bytes.end());
  CHECK(text.find("<svg") != std::string::npos);
  CHECK(text.find(">living</text>") != std::string::npos);
  CHECK(text.find(">bedroom2</text>") != std::string::npos);
}

TEST(MapToolEndToEnd, ExportGridShowsTheHomesWallsWhereTheyAre) {
  const std::string prefix = dir() + "/home_grid";
  const Run r = run_map("export-grid " + home_map() + " --out " + prefix);
  CHECK_EQUAL(0, r.exit_code);
  GridFile g;
  std::string header;
  CHECK_TEXT(read_grid(prefix, &g, &header), header.c_str());
  DOUBLES_EQUAL(0.05, g.resolution_m, 1e-12);
  // The house is 10 m x 5 m: the grid covers it with half a metre of margin, and no more than that.
  CHECK(g.width * g.resolution_m >= 10.0 && g.width * g.resolution_m <= 11.5);
  CHECK(g.height * g.resolution_m >= 5.0 && g.height * g.resolution_m <= 6.5);
  const std::vector<char> yaml = read_all(prefix + ".yaml");
  const std::string y(yaml.begin(), yaml.end());
  CHECK(y.find("image: home_grid.pgm\n") != std::string::npos);
  CHECK(y.find("negate: 0\n") != std::string::npos);
  CHECK(y.find("occupied_thresh: 0.65\n") != std::string::npos);
  CHECK(y.find("free_thresh: 0.196\n") != std::string::npos);
  // Walls (home_world.cpp): the south wall's face y = 100 mm below the hall; the west wall's
  // face x = 100 mm; the middle wall y 2750-2850 above the living room's node (5900, 1300).
  CHECK(any_occupied(g, 1.0, 0.0, 1.0, 0.2));
  CHECK(any_occupied(g, 0.0, 0.7, 0.2, 0.7));
  CHECK(any_occupied(g, 5.9, 2.65, 5.9, 2.9));
  // Free where the robot's rays passed, unknown outside the house.
  LONGS_EQUAL(254, g.at(1.0, 1.0));
  LONGS_EQUAL(254, g.at(5.9, 2.0));
  LONGS_EQUAL(254, g.at(1.5, 1.5));  // the hall's node point
  LONGS_EQUAL(205, g.at(1.0, -0.3));
  LONGS_EQUAL(205, g.at(-0.3, 2.0));
}

TEST(MapToolEndToEnd, TheFeatureLevelCameraGivesItsOwnMapAndAnUnknownCameraIsAUsageError) {
  const std::string path = dir() + "/features2.map";
  const Run r = run_map("build --builtin home --camera features --out " + path);
  CHECK_EQUAL(0, r.exit_code);
  // The feature-level camera's home (docs/map-image.md): 25 objects, 1185 features, 215 000 bytes.
  CHECK_TEXT(has(r, "features camera, 5 nodes, 25 objects, 1185 features, 7 edges, 215000 bytes"),
             r.output.c_str());
  CHECK(read_all(path) != read_all(home_map()));
  CHECK_EQUAL(0, run_map("check " + path).exit_code);
  const Run bad = run_map("build --builtin home --camera laser --out " + dir() + "/bad.map");
  CHECK_EQUAL(1, bad.exit_code);
  CHECK_TEXT(has(bad, "--camera needs rendered or features"), bad.output.c_str());
}

TEST(MapToolEndToEnd, BuildFromAWorldFileGivesTheSameImageAsTheBuiltin) {
  const std::string world = dir() + "/home.world";
  const std::string text = sim::format_world(sim::builtin_home());
  write_all(world, std::vector<char>(text.begin(), text.end()));
  const Run r = run_map("build --world " + world + " --out " + dir() + "/from_file.map");
  CHECK_EQUAL(0, r.exit_code);
  CHECK(read_all(dir() + "/from_file.map") == read_all(home_map()));
  // Another seed measures again: another image of the same size class, still valid.
  const Run other = run_map("build --builtin home --seed 2 --out " + dir() + "/seed2.map");
  CHECK_EQUAL(0, other.exit_code);
  CHECK(read_all(dir() + "/seed2.map") != read_all(home_map()));
  CHECK_EQUAL(0, run_map("check " + dir() + "/seed2.map").exit_code);
}

TEST(MapToolEndToEnd, AMapperRecordingBuildsTheSameMapAsTheSimulatorWalk) {
#ifdef HYBRIDLOC_SIM_BINARY
  const std::string rec = dir() + "/home.rec";
  const hybridloc::test::ToolRun recorded =
      hybridloc::test::run_tool(HYBRIDLOC_SIM_BINARY, "record --builtin home --camera features --out " + rec);
  CHECK_EQUAL(0, recorded.exit_code);
  CHECK_TEXT(has(recorded, "wrote " + rec + ": world 'home', features camera, 5 nodes, 31 scans along 15 m"),
             recorded.output.c_str());
  const std::string map = dir() + "/from_recording.map";
  const Run r = run_map("build --recording " + rec + " --out " + map);
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(
      has(r,
          "recording 'home', 5 nodes, 25 objects, 1185 features, 7 edges, 215000 bytes; 31 scans, 30 of "
          "30 steps matched"),
      r.output.c_str());
  CHECK_TRUE(read_all(map) == read_all(features_map()));  // the same bytes as the walk in one go
  // A recording that is not one: the reader's line and reason.
  const std::string bad = dir() + "/bad.rec";
  {
    std::ofstream f(bad);
    f << "hybridloc-recording 1\nscan 0 0 0 2 100 0\n";
  }
  const Run refused = run_map("build --recording " + bad + " --out " + map);
  CHECK_EQUAL(2, refused.exit_code);
  CHECK_TEXT(has(refused, bad + ": line 2: scan: N is 2, so 4 coordinates must follow, got 2"),
             refused.output.c_str());
#else
  FAIL("HYBRIDLOC_SIM_BINARY is not defined: the end-to-end test cannot find hybridloc-sim");
#endif
}

namespace {
// Runs hybridloc-map under `timeout 60`: a run that blocks or never ends fails (exit 124).
Run run_bounded(const std::string& args) {
#ifdef HYBRIDLOC_MAP_BINARY
  return hybridloc::test::run_tool("timeout 60 " HYBRIDLOC_MAP_BINARY, args);
#else
  return run_map(args);
#endif
}
}  // namespace

// Issue 23 item 7: no input that is not a regular file is read (a directory aborted with an uncaught
// std::ios_failure, exit 134; /dev/zero grew past 1 GB and never ended), and no exception leaves main.
TEST(MapToolEndToEnd, CheckOfADirectoryOrDevZeroIsRefused) {
  const Run d = run_bounded("check " + dir());
  CHECK_EQUAL(2, d.exit_code);
  CHECK_TEXT(has(d, dir() + ": a directory, not a regular file"), d.output.c_str());
  const Run z = run_bounded("check /dev/zero");  // a regression would hang: the run is bounded below too
  CHECK_EQUAL(2, z.exit_code);
  CHECK_TEXT(has(z, "/dev/zero: a device, not a regular file"), z.output.c_str());
  const std::string fifo = dir() + "/map.fifo";
  unlink(fifo.c_str());
  CHECK(mkfifo(fifo.c_str(), 0600) == 0);
  const Run f = run_bounded("check " + fifo);  // nobody writes it: the open must not block
  CHECK_EQUAL(2, f.exit_code);
  CHECK_TEXT(has(f, ": a FIFO, not a regular file"), f.output.c_str());
  const Run rec = run_bounded("build --recording " + fifo + " --out " + dir() + "/x.map");
  CHECK_EQUAL(2, rec.exit_code);
  CHECK_TEXT(has(rec, ": a FIFO, not a regular file"), rec.output.c_str());
  const Run world = run_bounded("build --world " + dir() + " --out " + dir() + "/x.map --camera features");
  CHECK_EQUAL(2, world.exit_code);
  CHECK_TEXT(has(world, ": a directory, not a regular file"), world.output.c_str());
  unlink(fifo.c_str());
  // A map image larger than the firmware holds is refused before it is read.
  const std::string big = dir() + "/big.map";
  FILE* out = fopen(big.c_str(), "wb");
  CHECK(out != nullptr);
  CHECK(fseek(out, 8L * 1024 * 1024, SEEK_SET) == 0);
  CHECK(fputc(0, out) == 0);
  fclose(out);
  const Run b = run_bounded("check " + big);
  unlink(big.c_str());
  CHECK_EQUAL(2, b.exit_code);
  CHECK_TEXT(has(b, "bytes, more than the 8388608 a map image may hold"), b.output.c_str());
}
