// SIFT keypoints and descriptors on synthetic images with known answers (blob scale, pattern
// orientation), the PCA-SIFT eigenspace file (projection, refusals), capacities and refusals, and
// zero heap across a full extraction. Real pictures: tests/host_sim/test_sift_real.cpp.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hybridloc/algo/sift.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

constexpr double kPiRad = 3.14159265358979323846;

CameraSiftBuffers g_buffers;
PcaEigenspace g_eigenspace;
GrayImage<kCameraMaxWidthPx, kCameraMaxHeightPx> g_image;
GrayImage<kCameraMaxWidthPx + 1, kCameraMaxHeightPx> g_big_image;
std::uint8_t g_file[kPcaFileBytes + 16];
std::size_t g_file_size = 0;

bool load_eigenspace_file() {
  std::FILE* f = std::fopen(HYBRIDLOC_PCA_EIGENSPACE_PATH, "rb");
  if (f == nullptr) return false;
  g_file_size = std::fread(g_file, 1, sizeof g_file, f);
  std::fclose(f);
  return g_file_size == kPcaFileBytes;
}

// Background 40, plus bright Gaussian blobs of peak `amp` (gray levels): blob k at (x, y), sigma s.
struct Blob {
  double x, y, sigma, amp;
};
void render(GrayImageRef& img, std::uint32_t w, std::uint32_t h, const Blob* blobs, std::size_t n) {
  CHECK(img.set_size(w, h) == Status::kOk);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      double v = 40.0;
      for (std::size_t k = 0; k < n; ++k) {
        const double dx = x - blobs[k].x, dy = y - blobs[k].y;
        v += blobs[k].amp * std::exp(-(dx * dx + dy * dy) / (2.0 * blobs[k].sigma * blobs[k].sigma));
      }
      img.at(x, y) = static_cast<std::uint8_t>(v > 255.0 ? 255.0 : v + 0.5);
    }
}

// A textured picture: a deterministic field of blobs of many sizes, rendered turned by turn_rad
// about the image centre (analytically: the blob centres turn, nothing is resampled).
void render_texture(GrayImageRef& img, std::uint32_t w, std::uint32_t h, double turn_rad = 0.0) {
  CHECK(img.set_size(w, h) == Status::kOk);
  std::uint32_t state = 12345u;
  auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  static float acc[(kCameraMaxWidthPx + 1) * kCameraMaxHeightPx];
  CHECK(static_cast<std::size_t>(w) * h <= sizeof acc / sizeof acc[0]);
  for (std::size_t i = 0; i < static_cast<std::size_t>(w) * h; ++i) acc[i] = 100.0f;
  for (int b = 0; b < 600; ++b) {
    const double bx = next() * w - 0.5 * w, by = next() * h - 0.5 * h;
    const double cx = 0.5 * w + std::cos(turn_rad) * bx - std::sin(turn_rad) * by;
    const double cy = 0.5 * h + std::sin(turn_rad) * bx + std::cos(turn_rad) * by;
    const double s = 1.5 + 10.0 * next() * next(), a = (next() - 0.5) * 160.0;
    const int r = static_cast<int>(3.0 * s) + 1;
    for (int y = static_cast<int>(cy) - r; y <= static_cast<int>(cy) + r; ++y)
      for (int x = static_cast<int>(cx) - r; x <= static_cast<int>(cx) + r; ++x) {
        if (x < 0 || y < 0 || x >= static_cast<int>(w) || y >= static_cast<int>(h)) continue;
        const double dx = x - cx, dy = y - cy;
        acc[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] +=
            static_cast<float>(a * std::exp(-(dx * dx + dy * dy) / (2.0 * s * s)));
      }
  }
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const float v = acc[static_cast<std::size_t>(y) * w + x];
      img.at(x, y) = static_cast<std::uint8_t>(v < 0.0f ? 0.0f : (v > 255.0f ? 255.0f : v));
    }
}

// The keypoint nearest to (x, y), or -1.
int nearest(Span<const Keypoint> kps, double x, double y, double* dist) {
  int best = -1;
  double bd = 1e30;
  for (std::size_t i = 0; i < kps.size(); ++i) {
    const double d = std::hypot(kps[i].x_px - x, kps[i].y_px - y);
    if (d < bd) {
      bd = d;
      best = static_cast<int>(i);
    }
  }
  *dist = bd;
  return best;
}

double wrap_deg(double a) {
  while (a > 180.0) a -= 360.0;
  while (a <= -180.0) a += 360.0;
  return a;
}

}  // namespace

TEST_GROUP(Sift){void setup() override{if (!g_eigenspace.loaded()) CHECK_TEXT(
    load_eigenspace_file() && g_eigenspace.load(Span<const std::uint8_t>(g_file, g_file_size)) == Status::kOk,
    "data/pca_sift/eigenspace.bin must load");
}
}
;

TEST(Sift, FindsTheScaleOfABlobOfKnownSigma) {
  SiftExtractor sift(g_buffers, &g_eigenspace);
  SiftParams params;
  params.descriptor = DescriptorKind::kNone;
  const double sigmas[] = {3.0, 5.0, 8.0};
  for (double sigma : sigmas) {
    const Blob blob{100.3, 90.7, sigma, 150.0};
    render(g_image, 200, 180, &blob, 1);
    CHECK(sift.extract(g_image, params) == Status::kOk);
    double dist = 0;
    const int k = nearest(sift.keypoints(), blob.x, blob.y, &dist);
    CHECK(k >= 0);
    const Keypoint& kp = sift.keypoints()[static_cast<std::size_t>(k)];
    DOUBLES_EQUAL(blob.x, kp.x_px, 0.3);
    DOUBLES_EQUAL(blob.y, kp.y_px, 0.3);
    // The normalised Laplacian of a Gaussian blob of sigma b peaks at scale b. The DoG between
    // sigma and k sigma (k = 2^(1/3)) equals it at sigma * sqrt((k^2 - 1) / (2 ln k)) = 1.127 sigma,
    // and a keypoint's sigma is the lower one: expected b / 1.127. Measured within 1.5 %.
    const double step = std::exp2(1.0 / 3.0);
    const double expected = sigma / std::sqrt((step * step - 1.0) / (2.0 * std::log(step)));
    DOUBLES_EQUAL(expected, kp.sigma_px, 0.025 * expected);
  }
}

TEST(Sift, OrientationTurnsWithTheRotatedPattern) {
  // Reference keypoints of a texture, then the same texture turned: each reference keypoint well
  // inside is found at its turned position, and one of its orientations is the reference's + turn.
  static Keypoint reference[kCameraMaxKeypoints];
  SiftExtractor sift(g_buffers, &g_eigenspace);
  SiftParams params;
  params.descriptor = DescriptorKind::kNone;
  const std::uint32_t w = 400, h = 400;
  render_texture(g_image, w, h);
  CHECK(sift.extract(g_image, params) == Status::kOk);
  const std::size_t n_ref = sift.keypoints().size();
  for (std::size_t i = 0; i < n_ref; ++i) reference[i] = sift.keypoints()[i];
  const double turns_deg[] = {30.0, 90.0, 145.0};
  for (double turn : turns_deg) {
    const double t = turn * kPiRad / 180.0;
    render_texture(g_image, w, h, t);
    CHECK(sift.extract(g_image, params) == Status::kOk);
    // Per reference keypoint found again: the smallest orientation error over its orientations.
    static double best_err[kCameraMaxKeypoints];
    std::size_t compared = 0, within3 = 0;
    for (std::size_t i = 0; i < n_ref; ++i) {
      const Keypoint& r = reference[i];
      const double bx = r.x_px - 0.5 * w, by = r.y_px - 0.5 * h;
      if (std::hypot(bx, by) > 150.0 || r.sigma_px < 2.0f) continue;
      const double x = 0.5 * w + std::cos(t) * bx - std::sin(t) * by;
      const double y = 0.5 * h + std::sin(t) * bx + std::cos(t) * by;
      double best = 1e9;
      for (const Keypoint& k : sift.keypoints()) {
        if (std::hypot(k.x_px - x, k.y_px - y) > 0.5 || std::fabs(k.sigma_px / r.sigma_px - 1.0f) > 0.05f)
          continue;
        const double err = std::fabs(wrap_deg((k.angle_rad - r.angle_rad) * 180.0 / kPiRad - turn));
        if (err < best) best = err;
      }
      if (best > 1e8) continue;
      best_err[compared++] = best;
      if (best < 3.0) ++within3;
    }
    // Median by partial selection.
    for (std::size_t a = 0; a <= compared / 2; ++a)
      for (std::size_t b = a + 1; b < compared; ++b)
        if (best_err[b] < best_err[a]) {
          const double tmp = best_err[a];
          best_err[a] = best_err[b];
          best_err[b] = tmp;
        }
    const double median_err = compared > 0 ? best_err[compared / 2] : 1e9;
    std::printf("turn %.0f deg: %zu keypoints found again, %zu within 3 deg, median error %.2f deg\n", turn,
                compared, within3, median_err);
    CHECK(compared > 60);
    // Measured: a quarter turn maps the pixel grid onto itself, 129 of 134 within 3 deg, median
    // 0.02 deg; 30 and 145 deg resample it (central differences are not isotropic), 74 of 124 and
    // 71 of 122 within 3 deg, medians 1.9 and 2.4 deg.
    const bool quarter = turn == 90.0;
    CHECK(median_err < (quarter ? 0.2 : 3.0));
    CHECK(within3 >= (quarter ? 0.9 : 0.5) * compared);
  }
}

TEST(Sift, EigenspaceFileIsOrthonormalAndProjectsItsOwnAxes) {
  // Components are unit and mutually orthogonal.
  for (std::size_t i = 0; i < kPcaOutputDim; i += 7)
    for (std::size_t j = i; j < kPcaOutputDim; j += 5) {
      double dot = 0.0;
      for (std::size_t c = 0; c < kPcaGradientDim; ++c)
        dot += g_eigenspace.component(i, c) * g_eigenspace.component(j, c);
      DOUBLES_EQUAL(i == j ? 1.0 : 0.0, dot, 1e-3);
    }
  CHECK(g_eigenspace.eigenvalue(0) >= g_eigenspace.eigenvalue(1));
  CHECK(g_eigenspace.eigenvalue(kPcaOutputDim - 1) > 0.0f);
  CHECK(g_eigenspace.training_patches() > 10000);
  // mean + 0.3 e_3 - 0.4 e_10 projects to (0.6, -0.8) on axes 3 and 10, zero elsewhere.
  static float g[kPcaGradientDim];
  for (std::size_t c = 0; c < kPcaGradientDim; ++c)
    g[c] =
        g_eigenspace.mean()[c] + 0.3f * g_eigenspace.component(3, c) - 0.4f * g_eigenspace.component(10, c);
  Descriptor d;
  CHECK(g_eigenspace.project(g, &d) == Status::kOk);
  for (std::size_t i = 0; i < kPcaOutputDim; ++i) {
    const double expected = i == 3 ? 0.6 : (i == 10 ? -0.8 : 0.0);
    DOUBLES_EQUAL(expected, d.v[i], 2e-3);
  }
  // The mean itself has no direction.
  CHECK(g_eigenspace.project(g_eigenspace.mean(), &d) == Status::kDegenerateGeometry);
}

TEST(Sift, EigenspaceLoadRefusesBadFilesByName) {
  static PcaEigenspace e;
  static std::uint8_t bad[kPcaFileBytes + 1];
  std::memcpy(bad, g_file, kPcaFileBytes);
  CHECK(e.load(Span<const std::uint8_t>(bad, 10)) == Status::kParseError);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kTruncated), static_cast<int>(e.last_error()));
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes - 1)) == Status::kParseError);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kTruncated), static_cast<int>(e.last_error()));
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes + 1)) == Status::kParseError);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kTrailingBytes), static_cast<int>(e.last_error()));
  bad[1000] ^= 0x40;
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes)) == Status::kCrcError);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kChecksumMismatch), static_cast<int>(e.last_error()));
  bad[1000] ^= 0x40;
  bad[8] = 2;  // version
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes)) == Status::kOutOfRange);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kUnsupportedVersion), static_cast<int>(e.last_error()));
  bad[8] = 1;
  bad[12] = 31;  // patch side
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes)) == Status::kOutOfRange);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kDimensionMismatch), static_cast<int>(e.last_error()));
  bad[12] = static_cast<std::uint8_t>(kPcaPatchSidePx);
  bad[0] = 'X';
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes)) == Status::kParseError);
  LONGS_EQUAL(static_cast<int>(PcaLoadError::kBadMagic), static_cast<int>(e.last_error()));
  CHECK_FALSE(e.loaded());
  STRCMP_EQUAL("eigenspace file checksum mismatch", pca_load_error_message(PcaLoadError::kChecksumMismatch));
  bad[0] = 'H';
  CHECK(e.load(Span<const std::uint8_t>(bad, kPcaFileBytes)) == Status::kOk);
  CHECK(e.loaded());
}

TEST(Sift, RefusesTooBigImagesOrHalvesThemOnRequest) {
  SiftExtractor sift(g_buffers, &g_eigenspace);
  SiftParams params;
  render_texture(g_big_image, kCameraMaxWidthPx + 1, kCameraMaxHeightPx);
  CHECK(sift.extract(g_big_image, params) == Status::kBufferTooSmall);
  LONGS_EQUAL(1, sift.counters().images_refused);
  LONGS_EQUAL(0, sift.keypoints().size());
  params.upsample = true;  // a camera image doubled does not fit the camera buffers either
  render_texture(g_image, 400, 300);
  CHECK(sift.extract(g_image, params) == Status::kBufferTooSmall);
  LONGS_EQUAL(2, sift.counters().images_refused);
  params.downscale_to_fit = true;
  CHECK(sift.extract(g_image, params) == Status::kOk);
  LONGS_EQUAL(1, sift.counters().images_downscaled);
  CHECK(sift.keypoints().size() > 50);
  // Keypoints are in input pixels even when the image was halved and doubled.
  for (const Keypoint& kp : sift.keypoints()) {
    CHECK(kp.x_px >= 0.0f && kp.x_px < 400.0f && kp.y_px >= 0.0f && kp.y_px < 300.0f);
  }
  params = SiftParams();
  params.scales_per_octave = 9;
  CHECK(sift.extract(g_image, params) == Status::kInvalidArgument);
  SiftExtractor no_eigenspace(g_buffers);
  CHECK(no_eigenspace.extract(g_image, SiftParams()) == Status::kInvalidArgument);
  static GrayImage<8, 8> tiny;
  CHECK(tiny.set_size(8, 8) == Status::kOk);
  CHECK(sift.extract(tiny, SiftParams()) == Status::kEmptyInput);
}

TEST(Sift, KeypointCapKeepsTheStrongestAndCountsTheRest) {
  SiftExtractor sift(g_buffers, &g_eigenspace);
  SiftParams params;
  params.descriptor = DescriptorKind::kSift128;
  render_texture(g_image, 640, 480);
  CHECK(sift.extract(g_image, params) == Status::kOk);
  const std::size_t all = sift.keypoints().size();
  CHECK(all > 300);
  LONGS_EQUAL(0, sift.counters().dropped_by_cap);
  // The response the 100th strongest has.
  static float responses[kCameraMaxKeypoints];
  for (std::size_t i = 0; i < all; ++i) responses[i] = sift.keypoints()[i].response;
  for (std::size_t i = 0; i < 100; ++i)
    for (std::size_t j = i + 1; j < all; ++j)
      if (responses[j] > responses[i]) {
        const float t = responses[i];
        responses[i] = responses[j];
        responses[j] = t;
      }
  params.max_keypoints = 100;
  CHECK(sift.extract(g_image, params) == Status::kOk);
  LONGS_EQUAL(100, sift.keypoints().size());
  LONGS_EQUAL(all - 100, sift.counters().dropped_by_cap);
  LONGS_EQUAL(all, sift.counters().keypoints_found);
  for (const Keypoint& kp : sift.keypoints()) CHECK(kp.response >= responses[99]);
  LONGS_EQUAL(100, sift.sift128().size());
  LONGS_EQUAL(0, sift.pca36().size());
}

TEST(Sift, FullExtractionAllocatesNothing) {
  SiftExtractor sift(g_buffers, &g_eigenspace);
  SiftParams params;
  params.descriptor = DescriptorKind::kBoth;
  render_texture(g_image, 640, 480);
  test::HeapGuard guard;
  const Status s = sift.extract(g_image, params);
  const std::size_t allocations = guard.stop();
  CHECK(s == Status::kOk);
  LONGS_EQUAL(0, allocations);
  CHECK(sift.keypoints().size() > 300);
  // Both descriptors are unit vectors.
  double n36 = 0, n128 = 0;
  for (float v : sift.pca36()[0].v) n36 += v * v;
  for (float v : sift.sift128()[0].v) n128 += v * v;
  DOUBLES_EQUAL(1.0, n36, 1e-4);
  DOUBLES_EQUAL(1.0, n128, 1e-4);
}
