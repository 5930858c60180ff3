// The CDR encodings of the recorder's messages (Image, CameraInfo, JointState, ViewFeatures, NodeMark),
// their size bounds, and the merged scan -> LaserScan ranges helper.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hybridloc/hal/ros2_cdr.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

using Bytes = std::vector<std::uint8_t>;

void append(Bytes& b, std::initializer_list<std::uint8_t> v) {
  b.insert(b.end(), v.begin(), v.end());
}
void append_u64(Bytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void check_bytes(const Bytes& expected, const std::uint8_t* actual, std::size_t size) {
  LONGS_EQUAL(expected.size(), size);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] != actual[i]) {
      char what[64];
      std::snprintf(what, sizeof what, "byte %zu: expected %02X, got %02X", i, expected[i], actual[i]);
      FAIL(what);
    }
  }
}

// A zero-terminated string of `n` copies of c.
std::string repeat(std::size_t n, char c) {
  return std::string(n, c);
}

constexpr std::size_t kBoundBufferSize = 1u << 20;
std::uint8_t g_out[kBoundBufferSize];

// Encodes with a buffer of exactly `bound` bytes: it must fit (the bound is an upper bound).
template <typename Msg, typename Encode>
std::size_t encode_within(const Msg& msg, Encode encode, std::size_t bound) {
  CHECK(bound <= kBoundBufferSize);
  const Result<std::size_t> n = encode(msg, Span<std::uint8_t>(g_out, bound));
  CHECK_TEXT(n.ok(), status_message(n.status()));
  CHECK(n.value() <= bound);
  return n.value();
}

}  // namespace

TEST_GROUP(Ros2CdrMessages){};

// Hand-computed: the encapsulation header, then body offsets (counted after it) in the comments.
TEST(Ros2CdrMessages, NodeMarkIsByteExact) {
  HybridlocNodeMark mark;
  mark.header.stamp.sec = 5;
  mark.header.stamp.nanosec = 7;
  mark.header.frame_id = "base_link";
  mark.node = "kitchen";
  mark.station = 1;
  mark.views = 8;
  std::uint8_t out[kCdrNodeMarkMaxSize];
  const Result<std::size_t> n = encode_node_mark(mark, out);
  CHECK(n.ok());
  Bytes expected = {0x00, 0x01, 0x00, 0x00};
  append(expected, {5, 0, 0, 0, 7, 0, 0, 0});                                       // 0: sec, 4: nanosec
  append(expected, {10, 0, 0, 0, 'b', 'a', 's', 'e', '_', 'l', 'i', 'n', 'k', 0});  // 8: frame_id
  append(expected, {0, 0});                                                         // 22: pad to 24
  append(expected, {8, 0, 0, 0, 'k', 'i', 't', 'c', 'h', 'e', 'n', 0});             // 24: node
  append(expected, {1, 0, 0, 0, 8, 0, 0, 0});                                       // 36: station, 40: views
  check_bytes(expected, out, n.value());
}

TEST(Ros2CdrMessages, JointStateIsByteExact) {
  const char* const names[2] = {"pan", "tilt"};
  const double position[2] = {0.5, -0.25};
  Ros2JointState js;
  js.header.stamp.sec = 1;
  js.header.frame_id = "";
  js.names = names;
  js.position = position;
  std::uint8_t out[kCdrJointStateMaxSize];
  const Result<std::size_t> n = encode_joint_state(js, out);
  CHECK(n.ok());
  Bytes expected = {0x00, 0x01, 0x00, 0x00};
  append(expected, {1, 0, 0, 0, 0, 0, 0, 0});                      // 0: sec, 4: nanosec
  append(expected, {1, 0, 0, 0, 0, 0, 0, 0});                      // 8: frame_id "" (length 1), pad to 16
  append(expected, {2, 0, 0, 0});                                  // 16: two names
  append(expected, {4, 0, 0, 0, 'p', 'a', 'n', 0});                // 20: "pan"
  append(expected, {5, 0, 0, 0, 't', 'i', 'l', 't', 0, 0, 0, 0});  // 28: "tilt", pad to 40
  append(expected, {2, 0, 0, 0, 0, 0, 0, 0});                      // 40: two positions, pad to 48
  append_u64(expected, 0x3FE0000000000000ull);                     // 48: 0.5
  append_u64(expected, 0xBFD0000000000000ull);                     // 56: -0.25
  append(expected, {0, 0, 0, 0, 0, 0, 0, 0});                      // 64: no velocity, 68: no effort
  check_bytes(expected, out, n.value());
}

TEST(Ros2CdrMessages, ImageIsByteExact) {
  const std::uint8_t pixels[6] = {1, 2, 3, 4, 5, 6};
  Ros2Image image;
  image.header.frame_id = "a";
  image.height = 2;
  image.width = 3;
  image.step = 3;
  image.data = pixels;
  std::uint8_t out[cdr_image_max_size(6)];
  const Result<std::size_t> n = encode_image(image, out);
  CHECK(n.ok());
  Bytes expected = {0x00, 0x01, 0x00, 0x00};
  append(expected, {0, 0, 0, 0, 0, 0, 0, 0});                    // 0: stamp
  append(expected, {2, 0, 0, 0, 'a', 0, 0, 0});                  // 8: frame_id, pad to 16
  append(expected, {2, 0, 0, 0, 3, 0, 0, 0});                    // 16: height, 20: width
  append(expected, {6, 0, 0, 0, 'm', 'o', 'n', 'o', '8', 0});    // 24: encoding
  append(expected, {0, 0});                                      // 34: is_bigendian, pad to 36
  append(expected, {3, 0, 0, 0, 6, 0, 0, 0, 1, 2, 3, 4, 5, 6});  // 36: step, 40: 6 bytes of data
  check_bytes(expected, out, n.value());
}

TEST(Ros2CdrMessages, CameraInfoLayout) {
  Ros2CameraInfo info;
  info.header.frame_id = "abc";  // body 8..15: length 4, "abc\0"
  info.height = 480;
  info.width = 640;
  info.distortion_model = "plumb_bob";  // body 24..37
  info.k[0] = 500.0;
  info.p[3] = -60.0;
  info.binning_x = 1;
  info.roi.do_rectify = true;
  std::uint8_t out[kCdrCameraInfoMaxSize];
  const Result<std::size_t> n = encode_camera_info(info, out);
  CHECK(n.ok());
  // d: count at body 40, no values; k at 48 (8-aligned), r at 120, p at 192, binning at 288, roi at 296.
  LONGS_EQUAL(4 + 296 + 16 + 1, n.value());
  std::uint32_t count = 1;
  std::memcpy(&count, out + 4 + 40, 4);
  LONGS_EQUAL(0, count);
  double k0 = 0.0;
  std::memcpy(&k0, out + 4 + 48, 8);
  DOUBLES_EQUAL(500.0, k0, 0.0);
  double r8 = 0.0;
  std::memcpy(&r8, out + 4 + 120 + 64, 8);
  DOUBLES_EQUAL(1.0, r8, 0.0);  // R identity by default
  double p3 = 0.0;
  std::memcpy(&p3, out + 4 + 192 + 24, 8);
  DOUBLES_EQUAL(-60.0, p3, 0.0);
  LONGS_EQUAL(1, out[4 + 296 + 16]);  // do_rectify
}

TEST(Ros2CdrMessages, ViewFeaturesLayout) {
  const float u[2] = {10.5f, 20.0f};
  const float v[2] = {30.0f, 40.25f};
  const float s[2] = {0.5f, 0.75f};
  const double points[6] = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  const float desc[4] = {0.1f, 0.2f, 0.3f, 0.4f};
  HybridlocViewFeatures f;
  f.header.frame_id = "base_link";  // body 8..21, pad to 24
  f.node = "hall";                  // 24..32, pad to 36
  f.station = 2;                    // 36
  f.view = 3;                       // 40, pad to 48
  f.pan_rad = 1.25;                 // 48
  f.tilt_rad = -0.5;                // 56
  f.descriptor_dim = 2;             // 64
  f.u_px = u;                       // 68: count, 72..79
  f.v_px = v;                       // 80, 84..91
  f.strength = s;                   // 92, 96..103
  f.points_m = points;              // 104: count, 112..159 (8-aligned)
  f.descriptors = desc;             // 160: count, 164..179
  std::uint8_t out[cdr_view_features_max_size(2, 2)];
  const Result<std::size_t> n = encode_view_features(f, out);
  CHECK(n.ok());
  LONGS_EQUAL(4 + 180, n.value());
  double pan = 0.0;
  std::memcpy(&pan, out + 4 + 48, 8);
  DOUBLES_EQUAL(1.25, pan, 0.0);
  std::uint32_t points_count = 0;
  std::memcpy(&points_count, out + 4 + 104, 4);
  LONGS_EQUAL(2, points_count);
  double z1 = 0.0;
  std::memcpy(&z1, out + 4 + 112 + 40, 8);
  DOUBLES_EQUAL(6.0, z1, 0.0);
  float last = 0.0f;
  std::memcpy(&last, out + 4 + 176, 4);
  DOUBLES_EQUAL(0.4f, last, 0.0);
}

TEST(Ros2CdrMessages, RefusesBadSizesAndNames) {
  static std::uint8_t out[4096];
  const float u[2] = {1.0f, 2.0f};
  const double points[6] = {};
  const float desc[72] = {};
  HybridlocViewFeatures f;
  f.node = "n";
  f.u_px = u;
  f.v_px = u;
  f.strength = u;
  f.points_m = points;
  f.descriptors = desc;
  CHECK(encode_view_features(f, out).ok());
  f.points_m = Span<const double>(points, 5);
  CHECK(encode_view_features(f, out).status() == Status::kInvalidArgument);
  f.points_m = points;
  f.descriptors = Span<const float>(desc, 71);
  CHECK(encode_view_features(f, out).status() == Status::kInvalidArgument);
  f.descriptors = desc;
  f.v_px = Span<const float>(u, 1);
  CHECK(encode_view_features(f, out).status() == Status::kInvalidArgument);
  f.v_px = u;
  f.node = "";
  CHECK(encode_view_features(f, out).status() == Status::kInvalidArgument);
  const std::string long_name = repeat(kCdrNodeNameCapacity + 1, 'x');
  f.node = long_name.c_str();
  CHECK(encode_view_features(f, out).status() == Status::kInvalidArgument);
  f.node = long_name.c_str() + 1;  // exactly the capacity
  CHECK(encode_view_features(f, out).ok());
  CHECK(encode_view_features(f, Span<std::uint8_t>(out, 100)).status() == Status::kBufferTooSmall);

  HybridlocNodeMark mark;
  CHECK(encode_node_mark(mark, out).status() == Status::kInvalidArgument);  // no node name

  const char* const names[2] = {"pan", "tilt"};
  const double one[1] = {0.0};
  Ros2JointState js;
  js.names = names;
  js.velocity = one;
  CHECK(encode_joint_state(js, out).status() == Status::kInvalidArgument);

  const std::uint8_t pixels[6] = {};
  Ros2Image image;
  image.height = 2;
  image.step = 2;
  image.data = pixels;  // 6 bytes, not 2 * 2
  CHECK(encode_image(image, out).status() == Status::kInvalidArgument);
  image.step = 3;
  CHECK(encode_image(image, out).ok());

  const double d[kCdrDistortionCapacity + 1] = {};
  Ros2CameraInfo info;
  info.d = d;
  CHECK(encode_camera_info(info, out).status() == Status::kInvalidArgument);
}

// Every string at (or up to 7 bytes below) its capacity, so that every alignment pads its most: the
// encodings fit buffers of the bound's size.
TEST(Ros2CdrMessages, MaxSizesAreUpperBounds) {
  static float floats[kCdrViewFeaturesCapacity * kCdrDescriptorDimCapacity];
  static double points[3 * kCdrViewFeaturesCapacity];
  static std::uint8_t pixels[1000];
  const double d[kCdrDistortionCapacity] = {};
  std::size_t largest_image = 0, largest_info = 0, largest_joints = 0, largest_features = 0, largest_mark = 0;
  for (std::size_t a = 0; a < 8; ++a) {
    for (std::size_t b = 0; b < 8; ++b) {
      const std::string frame = repeat(kCdrFrameIdCapacity - a, 'f');
      const std::string encoding = repeat(kCdrEncodingCapacity - b, 'e');
      const std::string node = repeat(kCdrNodeNameCapacity - b, 'n');
      const std::string joint = repeat(kCdrJointNameCapacity - b, 'j');
      Ros2Image image;
      image.header.frame_id = frame.c_str();
      image.encoding = encoding.c_str();
      image.height = 10;
      image.step = 100;
      image.data = pixels;
      largest_image = std::max(largest_image, encode_within(image, encode_image, cdr_image_max_size(1000)));
      Ros2CameraInfo info;
      info.header.frame_id = frame.c_str();
      info.distortion_model = encoding.c_str();
      info.d = Span<const double>(d, kCdrDistortionCapacity - a);
      largest_info = std::max(largest_info, encode_within(info, encode_camera_info, kCdrCameraInfoMaxSize));
      const char* names[kCdrJointCapacity];
      for (const char*& name : names) name = joint.c_str();
      Ros2JointState js;
      js.header.frame_id = frame.c_str();
      js.names = names;
      js.position = Span<const double>(points, kCdrJointCapacity);
      js.velocity = js.position;
      js.effort = js.position;
      largest_joints = std::max(largest_joints, encode_within(js, encode_joint_state, kCdrJointStateMaxSize));
      HybridlocNodeMark mark;
      mark.header.frame_id = frame.c_str();
      mark.node = node.c_str();
      largest_mark = std::max(largest_mark, encode_within(mark, encode_node_mark, kCdrNodeMarkMaxSize));
      HybridlocViewFeatures f;
      f.header.frame_id = frame.c_str();
      f.node = node.c_str();
      const std::size_t features = b == 0 ? kCdrViewFeaturesCapacity : 3;
      f.descriptor_dim = b == 0 ? kCdrDescriptorDimCapacity : 5;
      f.u_px = Span<const float>(floats, features);
      f.v_px = f.u_px;
      f.strength = f.u_px;
      f.points_m = Span<const double>(points, 3 * features);
      f.descriptors = Span<const float>(floats, features * f.descriptor_dim);
      const std::size_t bound = cdr_view_features_max_size(features, f.descriptor_dim);
      const std::size_t size = encode_within(f, encode_view_features, bound);
      if (b == 0) largest_features = std::max(largest_features, size);
    }
  }
  // How close the bounds are (at most the few padding bytes an alignment cannot need at once).
  CHECK(cdr_image_max_size(1000) - largest_image <= 8);
  CHECK(kCdrCameraInfoMaxSize - largest_info <= 8);
  CHECK(kCdrJointStateMaxSize - largest_joints <= 8 * (kCdrJointCapacity + 2));
  CHECK(kCdrNodeMarkMaxSize - largest_mark <= 8);
  CHECK(cdr_view_features_max_size(kCdrViewFeaturesCapacity, kCdrDescriptorDimCapacity) - largest_features <=
        16);
}

TEST(Ros2CdrMessages, EncodingAllocatesNothing) {
  const char* const names[2] = {"pan", "tilt"};
  const double position[2] = {0.5, -0.25};
  static std::uint8_t out[4096];
  test::HeapGuard guard;
  Ros2JointState js;
  js.names = names;
  js.position = position;
  CHECK(encode_joint_state(js, out).ok());
  HybridlocNodeMark mark;
  mark.node = "a";
  CHECK(encode_node_mark(mark, out).ok());
  Ros2CameraInfo info;
  CHECK(encode_camera_info(info, out).ok());
  LONGS_EQUAL(0, guard.stop());
}

TEST(Ros2CdrMessages, SchemasNameTheirDependencies) {
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  const struct {
    const char* text;
    const char* deps[3];
  } cases[] = {
      {kRos2ImageSchema, {"std_msgs/Header", "builtin_interfaces/Time", nullptr}},
      {kRos2CameraInfoSchema, {"std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/RegionOfInterest"}},
      {kRos2JointStateSchema, {"std_msgs/Header", "builtin_interfaces/Time", nullptr}},
      {kHybridlocViewFeaturesSchema, {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Point"}},
      {kHybridlocNodeMarkSchema, {"std_msgs/Header", "builtin_interfaces/Time", nullptr}},
  };
  for (const auto& c : cases) {
    const std::string text = c.text;
    for (const char* dep : c.deps) {
      if (dep != nullptr) CHECK_TEXT(text.find(sep + dep + "\n") != std::string::npos, dep);
    }
  }
  STRCMP_EQUAL("hybridloc_msgs/msg/ViewFeatures", kHybridlocViewFeaturesSchemaName);
  STRCMP_EQUAL("hybridloc_msgs/msg/NodeMark", kHybridlocNodeMarkSchemaName);
  STRCMP_EQUAL("sensor_msgs/msg/Image", kRos2ImageSchemaName);
  STRCMP_EQUAL("sensor_msgs/msg/CameraInfo", kRos2CameraInfoSchemaName);
  STRCMP_EQUAL("sensor_msgs/msg/JointState", kRos2JointStateSchemaName);
}

TEST_GROUP(ScanPointsToRanges){};

namespace {

MergedPoint point(double x_mm, double y_mm) {
  MergedPoint p;
  p.x_mm = static_cast<float>(x_mm);
  p.y_mm = static_cast<float>(y_mm);
  return p;
}

std::size_t finite_bins(const float* ranges) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kScanBins; ++i) n += std::isfinite(ranges[i]) ? 1 : 0;
  return n;
}

}  // namespace

TEST(ScanPointsToRanges, KnownPointsLandInTheirBins) {
  const MergedPoint points[] = {
      point(1000.0, 0.0),     // bearing 0: bin 720
      point(0.0, 1000.0),     // +pi/2: bin 1080
      point(0.0, -500.0),     // -pi/2: bin 360
      point(-2000.0, 0.0),    // +pi: bin 0 (the same direction as -pi)
      point(1500.0, 1500.0),  // +pi/4: bin 900, 2.1213 m
      point(0.0, 0.0),        // skipped
  };
  float ranges[kScanBins];
  CHECK(ok(scan_points_to_ranges(points, ranges)));
  DOUBLES_EQUAL(1.0, ranges[720], 0.0);
  DOUBLES_EQUAL(1.0, ranges[1080], 0.0);
  DOUBLES_EQUAL(0.5, ranges[360], 0.0);
  DOUBLES_EQUAL(2.0, ranges[0], 0.0);
  DOUBLES_EQUAL(2.12132, ranges[900], 1e-5);
  LONGS_EQUAL(5, finite_bins(ranges));
  CHECK(std::isinf(ranges[719]) && ranges[719] > 0.0f);
  // Bin i is at bearing -pi + i * 0.25 deg: angle_max is pi - 0.25 deg.
  DOUBLES_EQUAL(0.0, kScanAngleMinRad + 720 * kScanAngleIncrementRad, 1e-12);
  DOUBLES_EQUAL(kPi / 720.0, kScanAngleIncrementRad, 1e-15);
}

TEST(ScanPointsToRanges, TheNearestPointOfABinWinsAndBearingsRound) {
  const double deg = kPi / 180.0;
  const MergedPoint points[] = {
      point(3000.0, 0.0),
      point(2000.0 * std::cos(0.1 * deg), 2000.0 * std::sin(0.1 * deg)),      // bin 720, nearer
      point(4000.0 * std::cos(0.13 * deg), 4000.0 * std::sin(0.13 * deg)),    // rounds up: bin 721
      point(1000.0 * std::cos(-0.12 * deg), 1000.0 * std::sin(-0.12 * deg)),  // bin 720, nearest
      point(-1000.0, -1.0),                                                   // bearing just above -pi: bin 0
  };
  float ranges[kScanBins];
  CHECK(ok(scan_points_to_ranges(points, ranges)));
  DOUBLES_EQUAL(1.0, ranges[720], 1e-6);
  DOUBLES_EQUAL(4.0, ranges[721], 1e-6);
  DOUBLES_EQUAL(1.0, ranges[0], 1e-6);
  LONGS_EQUAL(3, finite_bins(ranges));
}

// The bearing of a bin differs from its point's by at most half an increment (0.125 deg).
TEST(ScanPointsToRanges, TheBearingErrorIsAtMostHalfAnIncrement) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  float ranges[kScanBins];
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double a = angle(rng);
    const MergedPoint p = point(5000.0 * std::cos(a), 5000.0 * std::sin(a));
    CHECK(ok(scan_points_to_ranges(Span<const MergedPoint>(&p, 1), ranges)));
    std::size_t bin = kScanBins;
    for (std::size_t i = 0; i < kScanBins; ++i) {
      if (std::isfinite(ranges[i])) bin = i;
    }
    CHECK(bin < kScanBins);
    double err = std::fabs(std::atan2(p.y_mm, p.x_mm) - (kScanAngleMinRad + bin * kScanAngleIncrementRad));
    if (err > kPi) err = 2.0 * kPi - err;
    worst = std::max(worst, err);
  }
  CHECK(worst <= kScanAngleIncrementRad / 2.0 + 1e-9);
  CHECK(worst > kScanAngleIncrementRad / 2.0 * 0.95);  // and the bound is reached
}

TEST(ScanPointsToRanges, RefusesABadSizeOrANonFinitePoint) {
  float ranges[kScanBins + 1];
  CHECK(scan_points_to_ranges({}, Span<float>(ranges, kScanBins - 1)) == Status::kInvalidArgument);
  CHECK(scan_points_to_ranges({}, Span<float>(ranges, kScanBins + 1)) == Status::kInvalidArgument);
  const MergedPoint bad[2] = {point(1000.0, 0.0), point(std::numeric_limits<double>::quiet_NaN(), 0.0)};
  CHECK(scan_points_to_ranges(bad, Span<float>(ranges, kScanBins)) == Status::kNonFiniteInput);
  LONGS_EQUAL(0, finite_bins(ranges));
  CHECK(ok(scan_points_to_ranges({}, Span<float>(ranges, kScanBins))));
  LONGS_EQUAL(0, finite_bins(ranges));
}
