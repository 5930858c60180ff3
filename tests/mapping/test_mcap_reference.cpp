// A bag written by the reference implementation (tests/mcap_reference/write.mjs: @mcap/core's chunked
// McapWriter, CDR by @foxglove/rosmsg2-serialization) is read by our reader (mcap_recording.h) with
// the counts @mcap/core wrote, its images come back, a cut of it reads to the last complete record,
// and it builds a map with labels. Skipped when tests/mcap_reference/node_modules is absent
// (scripts/test.sh installs it: npm ci there) or node is not installed.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hybridloc/algo/map_model.h"
#include "hybridloc/mapping/labels_file.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording_map.h"
#include "mapping/mcap_walk_writer.h"
#include "support/run_tool.h"
#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;

namespace {

algo::Map g_reference_map;  // megabytes: static storage

// Writes the reference bag to `path`; false (and why) when the reference cannot run here.
bool write_reference_bag(const std::string& path, const char* chunk_size, std::string* why) {
  const std::string dir = std::string(HYBRIDLOC_SOURCE_DIR) + "/tests/mcap_reference";
  if (access((dir + "/node_modules/@mcap/core/package.json").c_str(), R_OK) != 0) {
    *why = "tests/mcap_reference/node_modules absent (npm ci --no-audit --no-fund there)";
    return false;
  }
  if (test::run_tool("node", "--version").exit_code != 0) {
    *why = "node not installed";
    return false;
  }
  const test::ToolRun r = test::run_tool("node", dir + "/write.mjs " + path + " --chunk-size " + chunk_size);
  if (r.exit_code != 0) {
    *why = "write.mjs failed: " + r.output;
    return false;
  }
  return true;
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_GROUP(McapReference){void setup() override{g_reference_map.clear();
}
}
;

TEST(McapReference, ABagWrittenByMcapCoreReadsAndBuildsAMap) {
  const std::string path = "/tmp/hybridloc_mcap_reference_" + std::to_string(getpid()) + ".mcap";
  std::string why;
  if (!write_reference_bag(path, "4096", &why)) {
    if (why.find("write.mjs failed") == 0) FAIL(why.c_str());
    HYBRIDLOC_SKIP_TEST(why.c_str());
  }
  Recording rec;
  McapRecordingInfo info;
  std::string error;
  const bool read = read_mcap_recording(path, McapReadOptions(), &rec, &info, &error);
  const std::vector<std::uint8_t> bytes = read_bytes(path);
  unlink(path.c_str());
  CHECK_TRUE_TEXT(read, error.c_str());
  CHECK(info.complete);
  STRCMP_EQUAL("ros2", info.profile.c_str());
  LONGS_EQUAL(43, info.messages);  // as @mcap/core's Statistics counts them (read.mjs)
  LONGS_EQUAL(2, info.nodes);
  LONGS_EQUAL(4, info.views);
  LONGS_EQUAL(0, info.compressed_chunks_skipped);
  LONGS_EQUAL(8, rec.scans.size());
  LONGS_EQUAL(2, rec.nodes.size());
  LONGS_EQUAL(3, rec.nodes[0].views.size());
  LONGS_EQUAL(1, rec.nodes[0].views[2].station);
  DOUBLES_EQUAL(14.0, rec.nodes[0].features[2].u_px, 0.0);
  DOUBLES_EQUAL(2040.0 / 1.02, rec.scans[2].odometry.x_mm, 1e-6);

  Labels labels;
  CHECK_TRUE_TEXT(parse_labels(R"({"format": "hybridloc-labels", "version": 1,
      "origin": {"x_mm": 1000, "y_mm": 1000, "theta_deg": 0},
      "nodes": [{"name": "kitchen", "views": [{"view": 0, "objects": [
        {"label": "clock", "polygon_px": [[5, 10], [40, 10], [40, 30], [5, 30]]}]}]}]})",
                               &labels, &error),
                  error.c_str());
  CHECK_TRUE_TEXT(apply_labels(labels, &rec, &error), error.c_str());
  RecordingMapReport report;
  CHECK_TRUE_TEXT(
      build_map_from_recording(rec, RecordingMapOptions(), &g_reference_map, &report) == Status::kOk,
      report.failure.c_str());
  LONGS_EQUAL(2, g_reference_map.node_count());
  LONGS_EQUAL(1, g_reference_map.object_count());
  DOUBLES_EQUAL(4500.0, g_reference_map.node(1).pose_in_map.x_mm, 30.0);
  DOUBLES_EQUAL(2000.0, g_reference_map.node(1).pose_in_map.y_mm, 30.0);

  // The images, and cuts inside the chunks.
  const std::string again = path + ".cut";
  for (std::size_t cut = bytes.size() / 5; cut < bytes.size(); cut += bytes.size() / 5) {
    CHECK(test::write_file(again,
                           std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(cut))));
    Recording part;
    McapRecordingInfo part_info;
    CHECK_TRUE_TEXT(read_mcap_recording(again, McapReadOptions(), &part, &part_info, &error), error.c_str());
    CHECK_FALSE(part_info.complete);
    CHECK(part_info.messages < info.messages);
    CHECK(part.scans.size() <= rec.scans.size());
  }
  CHECK(test::write_file(again, bytes));
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  CHECK_TRUE_TEXT(read_mcap_view_image(again, "kitchen", 1, &width, &height, &pixels, &error), error.c_str());
  unlink(again.c_str());
  LONGS_EQUAL(16, width);
  LONGS_EQUAL(12, height);
  LONGS_EQUAL((5 * 7 + 1) & 0xFF, pixels[5]);
}
