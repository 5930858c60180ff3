// hybridloc-train-pca: trains the PCA-SIFT eigenspace offline (Ke & Sukthankar 2004) and writes the
// versioned file that PcaEigenspace::load() reads (layout in algo/include/hybridloc/algo/pca_sift.h).
//
//   hybridloc-train-pca --out data/pca_sift/eigenspace.bin [--max-per-image N] [--upsample 0|1] PICTURE...
//
// For every picture: SIFT keypoints with the firmware's extractor (same parameters as the default
// extraction), and each keypoint's unit gradient vector (kPcaGradientDim) through the extractor's
// gradient sink. Then the mean and the covariance of all vectors (double), and its kPcaOutputDim
// leading eigenvectors by subspace iteration (block of 2 x kPcaOutputDim, Rayleigh-Ritz at the end).
// Deterministic: the same pictures in the same order give the same file. Never train on the
// evaluation images (graf, box, aloe): the tool refuses file names that contain them.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/pca_sift.h"
#include "hybridloc/base/program_options.h"
#include "hybridloc/algo/sift.h"
#include "hybridloc/sim/picture_file.h"

namespace {

using namespace hybridloc;

using TrainBuffers = algo::SiftBuffers<2600, 2240, 16384>;
constexpr int kDim = static_cast<int>(algo::kPcaGradientDim);
constexpr int kOut = static_cast<int>(algo::kPcaOutputDim);

struct Collector {
  std::vector<float> vectors;  // n x kDim, row-major
  std::size_t count() const { return vectors.size() / static_cast<std::size_t>(kDim); }
};

void collect(void* user, const algo::Keypoint&, const float* gradient) {
  auto* c = static_cast<Collector*>(user);
  c->vectors.insert(c->vectors.end(), gradient, gradient + kDim);
}

void put_u32(std::vector<std::uint8_t>* out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out->push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}
void put_f32(std::vector<std::uint8_t>* out, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  put_u32(out, bits);
}

bool is_evaluation_image(const std::string& path) {
  std::string base =
      path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  std::transform(base.begin(), base.end(), base.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return base.find("graf") != std::string::npos || base.find("box") != std::string::npos ||
         base.find("aloe") != std::string::npos;
}

void print_usage(std::FILE* f) {
  std::fprintf(f,
               "usage: hybridloc-train-pca --out FILE [--max-per-image N] [--upsample 0|1] PICTURE...\n"
               "       hybridloc-train-pca --help | -h | --version\n");
}

}  // namespace

int main(int argc, char** argv) {
  const ProgramOption asked = find_program_option(argc, argv);
  if (asked == ProgramOption::kHelp) {
    print_usage(stdout);
    return 0;
  }
  if (asked == ProgramOption::kVersion) {
    print_version(stdout, "hybridloc-train-pca", algo::kMapImageFormatVersion);
    return 0;
  }
  std::string out_path;
  int max_per_image = 2000;
  int upsample = 1;
  std::vector<std::string> pictures;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--max-per-image" && i + 1 < argc) {
      max_per_image = std::atoi(argv[++i]);
    } else if (a == "--upsample" && i + 1 < argc) {
      upsample = std::atoi(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hybridloc-train-pca: unknown option %s\n", a.c_str());
      print_usage(stderr);
      return 2;
    } else {
      pictures.push_back(a);
    }
  }
  if (out_path.empty() || pictures.empty() || max_per_image < 1) {
    print_usage(stderr);
    return 2;
  }
  auto buffers = std::make_unique<TrainBuffers>();
  algo::SiftExtractor sift(*buffers);
  Collector collector;
  sift.set_gradient_sink(&collect, &collector);
  algo::SiftParams params;
  params.descriptor = algo::DescriptorKind::kNone;
  params.upsample = upsample != 0;
  params.downscale_to_fit = true;
  std::uint32_t images = 0;
  for (const std::string& path : pictures) {
    if (is_evaluation_image(path)) {
      std::fprintf(stderr, "hybridloc-train-pca: %s is an evaluation image; refusing to train on it\n",
                   path.c_str());
      return 2;
    }
    sim::Picture pic;
    std::string error;
    if (!sim::read_picture(path, &pic, &error)) {
      std::fprintf(stderr, "hybridloc-train-pca: %s\n", error.c_str());
      return 1;
    }
    std::vector<std::uint8_t> pixels = pic.gray;
    GrayImageRef image(pixels.data(), pixels.size());
    (void)image.set_size(static_cast<std::uint32_t>(pic.width_px), static_cast<std::uint32_t>(pic.height_px));
    // Run once to learn the count, then keep only the strongest max_per_image (the cap keeps the
    // strongest; the sink sees every slot taken, so collect on a second run with the cap set).
    sift.set_gradient_sink(nullptr, nullptr);
    params.max_keypoints = 0;
    Status s = sift.extract(image, params);
    if (s != Status::kOk) {
      std::fprintf(stderr, "hybridloc-train-pca: %s: %s\n", path.c_str(), status_message(s));
      return 1;
    }
    const std::size_t found = sift.keypoints().size();
    std::vector<float> responses;
    for (const algo::Keypoint& kp : sift.keypoints()) responses.push_back(kp.response);
    std::sort(responses.begin(), responses.end(), std::greater<float>());
    const std::size_t keep = std::min<std::size_t>(found, static_cast<std::size_t>(max_per_image));
    const float min_response = keep > 0 ? responses[keep - 1] : 0.0f;
    const std::size_t before = collector.count();
    Collector all;
    sift.set_gradient_sink(&collect, &all);
    (void)sift.extract(image, params);
    // Keep the vectors of keypoints at or above the response of the keep-th strongest.
    std::size_t k = 0;
    for (const algo::Keypoint& kp : sift.keypoints()) {
      if (kp.response >= min_response && collector.count() - before < keep)
        collector.vectors.insert(collector.vectors.end(), all.vectors.begin() + static_cast<long>(k * kDim),
                                 all.vectors.begin() + static_cast<long>((k + 1) * kDim));
      ++k;
    }
    ++images;
    std::printf("%s: %dx%d, %zu keypoints, %zu patches kept\n", path.c_str(), pic.width_px, pic.height_px,
                found, collector.count() - before);
  }
  const std::size_t n = collector.count();
  if (n < static_cast<std::size_t>(kDim)) {
    std::fprintf(stderr, "hybridloc-train-pca: only %zu patches; need at least %d\n", n, kDim);
    return 1;
  }
  // Mean and covariance, accumulated in chunks (float products, double sums).
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(kDim);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(kDim, kDim);
  const std::size_t chunk = 2048;
  for (std::size_t a = 0; a < n; a += chunk) {
    const std::size_t m = std::min(chunk, n - a);
    Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(
        collector.vectors.data() + a * kDim, static_cast<Eigen::Index>(m), kDim);
    mean += x.colwise().sum().transpose().cast<double>();
    Eigen::MatrixXf xtx(kDim, kDim);
    xtx.setZero();
    xtx.selfadjointView<Eigen::Lower>().rankUpdate(x.transpose());
    cov += xtx.cast<double>();
  }
  mean /= static_cast<double>(n);
  cov = cov.selfadjointView<Eigen::Lower>();
  cov /= static_cast<double>(n);
  cov -= mean * mean.transpose();
  // Subspace iteration for the leading eigenvectors.
  const int block = 2 * kOut;
  Eigen::MatrixXd v(kDim, block);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (int c = 0; c < block; ++c)
    for (int r = 0; r < kDim; ++r) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      v(r, c) = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(v);
  v = qr.householderQ() * Eigen::MatrixXd::Identity(kDim, block);
  for (int it = 0; it < 60; ++it) {
    Eigen::MatrixXd w = cov * v;
    Eigen::HouseholderQR<Eigen::MatrixXd> q(w);
    v = q.householderQ() * Eigen::MatrixXd::Identity(kDim, block);
  }
  Eigen::MatrixXd small = v.transpose() * cov * v;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(small);
  // Eigen sorts ascending: take the last kOut, largest first.
  Eigen::MatrixXd basis(kDim, kOut);
  Eigen::VectorXd values(kOut);
  for (int i = 0; i < kOut; ++i) {
    basis.col(i) = v * es.eigenvectors().col(block - 1 - i);
    basis.col(i).normalize();
    values(i) = es.eigenvalues()(block - 1 - i);
  }
  const double total = cov.trace();
  std::printf(
      "%zu patches from %u pictures; variance kept by %d components: %.1f %% (first %.4g, last %.4g)\n", n,
      images, kOut, 100.0 * values.sum() / total, values(0), values(kOut - 1));

  std::vector<std::uint8_t> bytes;
  for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<std::uint8_t>(algo::kPcaFileMagic[k]));
  put_u32(&bytes, algo::kPcaFileVersion);
  put_u32(&bytes, static_cast<std::uint32_t>(algo::kPcaPatchSidePx));
  put_u32(&bytes, static_cast<std::uint32_t>(kDim));
  put_u32(&bytes, static_cast<std::uint32_t>(kOut));
  put_u32(&bytes, static_cast<std::uint32_t>(n));
  put_u32(&bytes, images);
  for (int c = 0; c < kDim; ++c) put_f32(&bytes, static_cast<float>(mean(c)));
  for (int i = 0; i < kOut; ++i)
    for (int c = 0; c < kDim; ++c) put_f32(&bytes, static_cast<float>(basis(c, i)));
  for (int i = 0; i < kOut; ++i) put_f32(&bytes, static_cast<float>(values(i)));
  put_u32(&bytes, algo::crc32_ieee(Span<const std::uint8_t>(bytes.data(), bytes.size())));
  if (bytes.size() != algo::kPcaFileBytes) {
    std::fprintf(stderr, "hybridloc-train-pca: internal error: %zu bytes, layout says %zu\n", bytes.size(),
                 algo::kPcaFileBytes);
    return 1;
  }
  std::ofstream out(out_path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "hybridloc-train-pca: %s: cannot write\n", out_path.c_str());
    return 1;
  }
  // Check what was written loads.
  auto check = std::make_unique<algo::PcaEigenspace>();
  const Status s = check->load(Span<const std::uint8_t>(bytes.data(), bytes.size()));
  std::printf("wrote %s (%zu bytes): %s\n", out_path.c_str(), bytes.size(),
              s == Status::kOk ? "loads" : algo::pca_load_error_message(check->last_error()));
  return s == Status::kOk ? 0 : 1;
}
