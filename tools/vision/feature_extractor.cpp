// FeatureExtractor (feature_extractor.h): SiftExtractor over heap-allocated buffers for the vision tool.
#include "feature_extractor.h"

#include <chrono>
#include <fstream>
#include <iterator>

namespace hybridloc::vision {

using Buffers = algo::SiftBuffers<kVisionMaxOctaveWidthPx, kVisionMaxOctaveHeightPx, kVisionMaxKeypoints>;

struct FeatureExtractor::Impl {
  std::unique_ptr<Buffers> buffers = std::make_unique<Buffers>();
  std::unique_ptr<algo::PcaEigenspace> eigenspace;
  std::string eigenspace_loaded_from;
};

bool parse_descriptor(const std::string& s, DescriptorChoice* out) {
  if (s == "pca-sift") {
    *out = DescriptorChoice::kPcaSift;
    return true;
  }
  if (s == "sift") {
    *out = DescriptorChoice::kSift;
    return true;
  }
  return false;
}

const char* descriptor_name(DescriptorChoice d) {
  return d == DescriptorChoice::kPcaSift ? "pca-sift" : "sift";
}

std::string default_eigenspace_path() {
#ifdef HYBRIDLOC_SOURCE_DIR
  return std::string(HYBRIDLOC_SOURCE_DIR) + "/data/pca_sift/eigenspace.bin";
#else
  return "data/pca_sift/eigenspace.bin";
#endif
}

FeatureExtractor::FeatureExtractor() : impl_(std::make_unique<Impl>()) {}
FeatureExtractor::~FeatureExtractor() = default;

bool FeatureExtractor::extract(const sim::Picture& picture, const ExtractOptions& options, ImageFeatures* out,
                               std::string* error) {
  auto fail = [error](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (out == nullptr) return fail("no output");
  *out = ImageFeatures();
  if (picture.empty() || picture.gray.size() != static_cast<std::size_t>(picture.width_px) *
                                                    static_cast<std::size_t>(picture.height_px)) {
    return fail("empty picture");
  }
  const std::size_t factor = options.upsample ? 2 : 1;
  const std::size_t max_w = kVisionMaxOctaveWidthPx / factor, max_h = kVisionMaxOctaveHeightPx / factor;
  if (static_cast<std::size_t>(picture.width_px) > max_w ||
      static_cast<std::size_t>(picture.height_px) > max_h) {
    return fail("picture of " + std::to_string(picture.width_px) + " x " + std::to_string(picture.height_px) +
                " px is over the vision tool's capacity of " + std::to_string(max_w) + " x " +
                std::to_string(max_h) + " px" +
                (options.upsample ? " (doubled first; --no-upsample takes twice the size)" : ""));
  }
  const bool pca = options.descriptors && options.descriptor == DescriptorChoice::kPcaSift;
  if (pca) {
    const std::string path =
        options.eigenspace_path.empty() ? default_eigenspace_path() : options.eigenspace_path;
    if (!impl_->eigenspace || impl_->eigenspace_loaded_from != path) {
      std::ifstream in(path, std::ios::binary);
      if (!in) return fail(path + ": cannot open the PCA-SIFT eigenspace");
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                            std::istreambuf_iterator<char>());
      auto e = std::make_unique<algo::PcaEigenspace>();
      const Status s = e->load(Span<const std::uint8_t>(bytes.data(), bytes.size()));
      if (s != Status::kOk) {
        return fail(path + ": not a usable PCA-SIFT eigenspace (" + status_message(s) + ": " +
                    algo::pca_load_error_message(e->last_error()) + ")");
      }
      impl_->eigenspace = std::move(e);
      impl_->eigenspace_loaded_from = path;
    }
  }
  // SiftExtractor reads through a GrayImageRef (non-const storage): work on a copy.
  std::vector<std::uint8_t> pixels = picture.gray;
  GrayImageRef image(pixels.data(), pixels.size());
  if (image.set_size(static_cast<std::uint32_t>(picture.width_px),
                     static_cast<std::uint32_t>(picture.height_px)) != Status::kOk) {
    return fail("picture does not fit its own buffer");
  }
  algo::SiftParams params;
  params.upsample = options.upsample;
  params.descriptor = !options.descriptors ? algo::DescriptorKind::kNone
                      : pca                ? algo::DescriptorKind::kPcaSift36
                                           : algo::DescriptorKind::kSift128;
  algo::SiftExtractor sift(*impl_->buffers, pca ? impl_->eigenspace.get() : nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = sift.extract(image, params);
  const auto t1 = std::chrono::steady_clock::now();
  if (s != Status::kOk) return fail(std::string("SIFT extraction refused the picture: ") + status_message(s));
  out->extraction_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out->dropped_by_cap = sift.counters().dropped_by_cap;
  const Span<const algo::Keypoint> kps = sift.keypoints();
  out->keypoints.assign(kps.begin(), kps.end());
  if (options.descriptors) {
    if (pca) {
      out->dim = algo::kDescriptorDim;
      for (const algo::Descriptor& d : sift.pca36())
        out->descriptors.insert(out->descriptors.end(), d.v, d.v + out->dim);
    } else {
      out->dim = algo::kSift128Dim;
      for (const algo::Sift128Descriptor& d : sift.sift128()) {
        out->descriptors.insert(out->descriptors.end(), d.v, d.v + out->dim);
      }
    }
    if (out->descriptors.size() != out->keypoints.size() * out->dim) return fail("descriptors missing");
  }
  return true;
}

}  // namespace hybridloc::vision
