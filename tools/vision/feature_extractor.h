// Feature extraction for the vision tool: a SIFT extractor (algo/sift.h) with buffers large enough
// for the aloe pair, allocated once on the heap, and the PCA-SIFT eigenspace read from its data file.
// Used by vision.cpp's commands and by the tool's tests (tests/host_sim/test_vision_*.cpp).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/sift.h"
#include "hybridloc/sim/picture_file.h"

namespace hybridloc::vision {

// Largest first octave the tool's buffers hold: the aloe pair (1282 x 1110) doubled (the default
// upsampling); keypoints kept per image.
inline constexpr std::size_t kVisionMaxOctaveWidthPx = 2600;
inline constexpr std::size_t kVisionMaxOctaveHeightPx = 2240;
inline constexpr std::size_t kVisionMaxKeypoints = 32768;

enum class DescriptorChoice { kPcaSift, kSift };
// "pca-sift" or "sift"; false for anything else.
bool parse_descriptor(const std::string& s, DescriptorChoice* out);
const char* descriptor_name(DescriptorChoice d);

struct ImageFeatures {
  std::vector<algo::Keypoint> keypoints;
  std::vector<float> descriptors;  // keypoints.size() x dim, empty when not asked for
  std::size_t dim = 0;
  double extraction_ms = 0.0;
  std::size_t dropped_by_cap = 0;  // weakest keypoints dropped to stay within kVisionMaxKeypoints
};

struct ExtractOptions {
  DescriptorChoice descriptor = DescriptorChoice::kSift;
  bool descriptors = true;      // false: keypoints only
  bool upsample = true;         // double the image first (Lowe, OpenCV); --no-upsample clears it
  std::string eigenspace_path;  // PCA-SIFT projection; empty = the repository's data file
};

// The repository's PCA-SIFT eigenspace (data/pca_sift/eigenspace.bin in the source tree).
std::string default_eigenspace_path();

class FeatureExtractor {
 public:
  FeatureExtractor();
  ~FeatureExtractor();
  FeatureExtractor(const FeatureExtractor&) = delete;
  FeatureExtractor& operator=(const FeatureExtractor&) = delete;

  // Keypoints (and descriptors) of a picture. False with *error: empty picture, over the
  // buffers' capacity, eigenspace missing or corrupt, or the extractor's refusal.
  bool extract(const sim::Picture& picture, const ExtractOptions& options, ImageFeatures* out,
               std::string* error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridloc::vision
