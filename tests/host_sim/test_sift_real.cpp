// SIFT on real pictures (host suite: pictures are decoded with host_sim's read_picture):
// graf1 -> graf3 correct matches against the ground-truth homography for PCA-SIFT-36 and SIFT-128,
// and descriptor stability under a quarter turn and a brightness change of box_in_scene.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/sift.h"
#include "hybridloc/sim/picture_file.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {

using BigBuffers = SiftBuffers<1600, 1280, 8192>;

struct Extracted {
  std::vector<Keypoint> kps;
  std::vector<Descriptor> pca;
  std::vector<Sift128Descriptor> sift;
};

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Fixture {
  std::unique_ptr<BigBuffers> buffers = std::make_unique<BigBuffers>();
  std::unique_ptr<PcaEigenspace> eigenspace = std::make_unique<PcaEigenspace>();
  Fixture() {
    const std::vector<std::uint8_t> bytes = read_bytes(HYBRIDLOC_PCA_EIGENSPACE_PATH);
    CHECK(eigenspace->load(Span<const std::uint8_t>(bytes.data(), bytes.size())) == Status::kOk);
  }
  Extracted extract(std::vector<std::uint8_t> pixels, int w, int h) {
    SiftExtractor sift(*buffers, eigenspace.get());
    GrayImageRef image(pixels.data(), pixels.size());
    CHECK(image.set_size(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)) == Status::kOk);
    SiftParams params;
    params.upsample = true;
    params.descriptor = DescriptorKind::kBoth;
    CHECK(sift.extract(image, params) == Status::kOk);
    Extracted e;
    e.kps.assign(sift.keypoints().begin(), sift.keypoints().end());
    e.pca.assign(sift.pca36().begin(), sift.pca36().end());
    e.sift.assign(sift.sift128().begin(), sift.sift128().end());
    return e;
  }
};

sim::Picture picture(const char* name) {
  sim::Picture p;
  std::string error;
  CHECK_TEXT(sim::read_picture(std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/images/" + name, &p, &error),
             error.c_str());
  return p;
}

// Nearest and second-nearest of a[i] in b by squared L2.
template <typename D>
int nearest(const D& q, const std::vector<D>& b, float* d1, float* d2) {
  *d1 = *d2 = 1e30f;
  int best = -1;
  for (std::size_t j = 0; j < b.size(); ++j) {
    const float s = squared_distance(q, b[j]);
    if (s < *d1) {
      *d2 = *d1;
      *d1 = s;
      best = static_cast<int>(j);
    } else if (s < *d2) {
      *d2 = s;
    }
  }
  return best;
}

template <typename D>
int correct_matches(const std::vector<D>& a, const std::vector<D>& b, const Extracted& ea,
                    const Extracted& eb, const double* h, int* matches) {
  int correct = 0;
  *matches = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    float d1 = 0, d2 = 0;
    const int j = nearest(a[i], b, &d1, &d2);
    if (j < 0 || !(d1 < 0.64f * d2)) continue;  // ratio 0.8 on distances
    ++*matches;
    const double x = ea.kps[i].x_px, y = ea.kps[i].y_px;
    const double w = h[6] * x + h[7] * y + h[8];
    const double px = (h[0] * x + h[1] * y + h[2]) / w, py = (h[3] * x + h[4] * y + h[5]) / w;
    if (std::hypot(px - eb.kps[static_cast<std::size_t>(j)].x_px,
                   py - eb.kps[static_cast<std::size_t>(j)].y_px) <= 3.0)
      ++correct;
  }
  return correct;
}

// Of the keypoints of `a` that `b` has at the mapped position (0.5 px, sigma within 3 %), the
// fraction whose nearest descriptor in all of b is that keypoint (or one at the same place).
template <typename D, typename MapFn>
double stable_fraction(const std::vector<D>& da, const std::vector<D>& db, const Extracted& a,
                       const Extracted& b, MapFn map, std::size_t* compared) {
  std::size_t n = 0, ok = 0;
  for (std::size_t i = 0; i < a.kps.size(); ++i) {
    double x = 0, y = 0;
    map(a.kps[i].x_px, a.kps[i].y_px, &x, &y);
    bool present = false;
    for (const Keypoint& k : b.kps)
      if (std::hypot(k.x_px - x, k.y_px - y) < 0.5 &&
          std::fabs(k.sigma_px / a.kps[i].sigma_px - 1.0f) < 0.03f)
        present = true;
    if (!present) continue;
    ++n;
    float d1 = 0, d2 = 0;
    const int j = nearest(da[i], db, &d1, &d2);
    const Keypoint& k = b.kps[static_cast<std::size_t>(j)];
    if (std::hypot(k.x_px - x, k.y_px - y) < 0.5) ++ok;
  }
  *compared = n;
  return n > 0 ? static_cast<double>(ok) / static_cast<double>(n) : 0.0;
}

}  // namespace

TEST_GROUP(SiftReal){};

TEST(SiftReal, Graf1ToGraf3CorrectMatchesBeatOpenCvsCount) {
  Fixture f;
  const sim::Picture g1 = picture("graf1.png"), g3 = picture("graf3.png");
  const Extracted a = f.extract(g1.gray, g1.width_px, g1.height_px);
  const Extracted b = f.extract(g3.gray, g3.width_px, g3.height_px);
  // H1to3p (OpenCV's FileStorage XML, 3 x 3 row-major under <data>).
  std::ifstream in(std::string(HYBRIDLOC_SHARED_DATA_DIR) + "/images/H1to3p.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::size_t at = text.find("<data>");
  CHECK(at != std::string::npos);
  std::stringstream nums(text.substr(at + 6));
  double h[9];
  for (double& v : h) CHECK(static_cast<bool>(nums >> v));
  int m128 = 0, m36 = 0;
  const int c128 = correct_matches(a.sift, b.sift, a, b, h, &m128);
  const int c36 = correct_matches(a.pca, b.pca, a, b, h, &m36);
  std::printf(
      "\ngraf1 -> graf3: %zu and %zu keypoints; SIFT-128 %d correct of %d; PCA-SIFT-36 %d correct of %d\n",
      a.kps.size(), b.kps.size(), c128, m128, c36, m36);
  // Measured 404 (SIFT-128) and 343 (PCA-SIFT-36); OpenCV 4.6 SIFT gets 394 on these images.
  CHECK(c128 >= 394);
  CHECK(c36 >= 330);
}

TEST(SiftReal, DescriptorsStayPutUnderAQuarterTurnAndABrightnessChange) {
  Fixture f;
  const sim::Picture p = picture("box_in_scene.png");
  const int w = p.width_px, h = p.height_px;
  const Extracted ref = f.extract(p.gray, w, h);
  // Quarter turn: new(x', y') = old(x, y) with x' = h - 1 - y, y' = x (an exact pixel permutation).
  std::vector<std::uint8_t> turned(p.gray.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) turned[static_cast<std::size_t>(x) * h + (h - 1 - y)] = p.at(x, y);
  const Extracted rot = f.extract(turned, h, w);
  // Darker and flatter: 0.6 I + 40.
  std::vector<std::uint8_t> dim(p.gray.size());
  for (std::size_t i = 0; i < dim.size(); ++i)
    dim[i] = static_cast<std::uint8_t>(0.6 * p.gray[i] + 40.0 + 0.5);
  const Extracted dark = f.extract(dim, w, h);
  // The quarter turn uses the doubled image's half-pixel grid: old (x, y) lands at (h - 1 - y, x).
  auto quarter = [h](double x, double y, double* ox, double* oy) {
    *ox = h - 1 - y;
    *oy = x;
  };
  auto same = [](double x, double y, double* ox, double* oy) {
    *ox = x;
    *oy = y;
  };
  std::size_t n_rot = 0, n_dark = 0, tmp = 0;
  const double rot36 = stable_fraction(ref.pca, rot.pca, ref, rot, quarter, &n_rot);
  const double rot128 = stable_fraction(ref.sift, rot.sift, ref, rot, quarter, &tmp);
  const double dark36 = stable_fraction(ref.pca, dark.pca, ref, dark, same, &n_dark);
  const double dark128 = stable_fraction(ref.sift, dark.sift, ref, dark, same, &tmp);
  std::printf(
      "\nbox_in_scene: %zu keypoints; quarter turn %zu found again, nearest descriptor right: PCA-36 %.3f "
      "SIFT-128 %.3f; brightness 0.6 I + 40: %zu found again, PCA-36 %.3f SIFT-128 %.3f\n",
      ref.kps.size(), n_rot, rot36, rot128, n_dark, dark36, dark128);
  // Measured: 900 of 984 found again after the turn, 742 after the brightness change (a lower
  // contrast loses the faintest); nearest descriptor right for 98.6 % (turn) and 99.3 % (brightness),
  // both descriptors.
  CHECK(n_rot > 850);
  CHECK(n_dark > 700);
  CHECK(rot36 >= 0.97);
  CHECK(rot128 >= 0.97);
  CHECK(dark36 >= 0.98);
  CHECK(dark128 >= 0.98);
}
