// A ROS 2 bag without /hybridloc/features (another robot's): the views come from its JointStates and
// rectified pairs with their CameraInfos, and their features are computed with the eigenspace
// (McapReadOptions::eigenspace_path): PCA-SIFT keypoints with their pixels and 3D points at the depth
// the pair's disparity says. Without an eigenspace such a bag gives nodes without views.
#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "hybridloc/base/gray_image.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "mapping/mcap_walk_writer.h"
#include "mapping/room_scans.h"
#include "support/synthetic_stereo.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::mapping;
using hybridloc::test::McapBytes;
using hybridloc::test::McapWalkWriter;

namespace {

constexpr std::uint32_t kW = 320, kH = 240;
constexpr double kFocalPx = 300.0, kBaselineM = 0.12, kDisparityPx = 20.0;

std::uint8_t g_left[kW * kH], g_right[kW * kH];

// Two views of one node: joints, left/right images and infos, no features; then the mark.
McapBytes bag_without_features() {
  GrayImageRef left(g_left, sizeof g_left), right(g_right, sizeof g_right);
  CHECK(test::make_stereo_pair(test::TextureParams{3}, kW, kH, kDisparityPx, kDisparityPx, 0, &left, &right));
  const std::vector<std::uint8_t> l(g_left, g_left + kW * kH), r(g_right, g_right + kW * kH);
  McapWalkWriter w;
  const test::Box room{0.0, 0.0, 4000.0, 3000.0};
  std::vector<std::pair<double, double>> pts;
  for (const algo::Point2& p : test::scan_at({1000, 1000, 0.0}, room)) pts.push_back({p.x_mm, p.y_mm});
  const std::uint64_t t = 1000000000ull;
  w.scan(t, 1000, 1000, 0.0, pts);
  for (int k = 0; k < 2; ++k) {
    const std::uint64_t s = t + 1000 * (k + 1);
    const double pan = k * algo::kPi;
    w.message(McapWalkWriter::kJoints, s, test::cdr_joint_state(s, pan, 0.0));
    w.message(McapWalkWriter::kLeft, s, test::cdr_image(s, "stereo_left_optical", kW, kH, l));
    w.message(McapWalkWriter::kRight, s, test::cdr_image(s, "stereo_right_optical", kW, kH, r));
    w.message(McapWalkWriter::kLeftInfo, s,
              test::cdr_camera_info(s, "stereo_left_optical", kW, kH, kFocalPx, kW / 2.0, kH / 2.0, 0.0));
    w.message(
        McapWalkWriter::kRightInfo, s,
        test::cdr_camera_info(s, "stereo_right_optical", kW, kH, kFocalPx, kW / 2.0, kH / 2.0, kBaselineM));
  }
  w.mark(t + 5000, "hall", 0, 2, t);
  return w.close();
}

}  // namespace

TEST_GROUP(McapImageFeatures){};

TEST(McapImageFeatures, ABagWithoutFeaturesGetsThemFromItsImages) {
  const std::string path = "/tmp/hybridloc_mcap_images_" + std::to_string(getpid()) + ".mcap";
  CHECK(test::write_file(path, bag_without_features()));
  McapReadOptions options;
  options.eigenspace_path = HYBRIDLOC_PCA_EIGENSPACE_PATH;
  options.camera_mount.height_mm = 1000.0;
  Recording rec;
  McapRecordingInfo info;
  std::string error;
  const bool read = read_mcap_recording(path, options, &rec, &info, &error);
  Recording plain;
  const bool read_plain = read_mcap_recording(path, McapReadOptions(), &plain, nullptr, &error);
  unlink(path.c_str());
  CHECK_TRUE_TEXT(read, error.c_str());
  CHECK(read_plain);
  LONGS_EQUAL(1, rec.nodes.size());
  LONGS_EQUAL(2, rec.nodes[0].views.size());
  LONGS_EQUAL(2, info.views);
  DOUBLES_EQUAL(algo::kPi, rec.nodes[0].views[1].pan_rad, 1e-12);
  const std::vector<RecordedFeature>& f = rec.nodes[0].features;
  CHECK(f.size() > 10);
  // Depth f B / d = 1800 mm in front of the camera: along the robot's x for view 0, behind for view 1
  // (pan pi); at the camera's height, 1000 mm, within the image's rows.
  std::size_t in_front = 0, behind = 0;
  for (const RecordedFeature& x : f) {
    CHECK(x.u_px >= 0.0f && x.u_px < kW);
    CHECK(x.v_px >= 0.0f && x.v_px < kH);
    CHECK(std::isfinite(x.feature.position_mm.x_mm));
    if (x.view == 0 && std::fabs(x.feature.position_mm.x_mm - 1800.0f) < 60.0f) ++in_front;
    if (x.view == 1 && std::fabs(x.feature.position_mm.x_mm + 1800.0f) < 60.0f) ++behind;
    CHECK(std::fabs(x.feature.position_mm.z_mm - 1000.0f) < 1000.0f);
  }
  CHECK(in_front * 10 >= 9 * (f.size() / 2));
  CHECK(behind > 0);
  // Without an eigenspace: the node, no views.
  LONGS_EQUAL(1, plain.nodes.size());
  LONGS_EQUAL(0, plain.nodes[0].views.size());
}
