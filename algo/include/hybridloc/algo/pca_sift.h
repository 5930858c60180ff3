// PcaEigenspace: the PCA-SIFT projection (Ke & Sukthankar 2004), a mean gradient vector and
// kPcaOutputDim eigenvectors of kPcaGradientDim gradients, parsed from the bytes of the versioned data
// file data/pca_sift/eigenspace.bin (written by tools/train_pca, hybridloc-train-pca; command in
// docs/features.md). Loaded once at init by whoever owns a SiftExtractor; SiftExtractor projects with it.
//
// File layout (little-endian):
//   char[8]  magic "HLPCASF1"
//   u32      version (kPcaFileVersion)
//   u32      patch side px, u32 gradient dim, u32 output dim   (must equal sift_config.h)
//   u32      training patches, u32 training images             (provenance, not checked)
//   f32[gradient dim]                 mean gradient vector (of unit-normalised vectors)
//   f32[output dim][gradient dim]     eigenvectors, largest eigenvalue first, unit norm
//   f32[output dim]                   eigenvalues
//   u32      CRC-32 (IEEE, as zlib) of every byte before it
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/sift_config.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

inline constexpr std::uint32_t kPcaFileVersion = 1;
inline constexpr char kPcaFileMagic[9] = "HLPCASF1";
inline constexpr std::size_t kPcaFileHeaderBytes = 8 + 6 * 4;
inline constexpr std::size_t kPcaFileBytes =
    kPcaFileHeaderBytes + 4 * (kPcaGradientDim + kPcaOutputDim * kPcaGradientDim + kPcaOutputDim) + 4;

// Why load() refused a file (the Status says the class of error, this says which check).
enum class PcaLoadError : std::uint8_t {
  kNone = 0,
  kTruncated,           // fewer bytes than the header or the dimensions announce (kParseError)
  kTrailingBytes,       // more bytes than announced (kParseError)
  kBadMagic,            // not an eigenspace file (kParseError)
  kUnsupportedVersion,  // version != kPcaFileVersion (kOutOfRange)
  kDimensionMismatch,   // patch side / dims differ from sift_config.h (kOutOfRange)
  kChecksumMismatch,    // CRC-32 differs (kCrcError)
  kNonFinite,           // NaN or infinity in the numbers (kNonFiniteInput)
};
const char* pca_load_error_message(PcaLoadError e);

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of bytes; the training tool writes it with this.
std::uint32_t crc32_ieee(Span<const std::uint8_t> bytes);

class PcaEigenspace {
 public:
  // Parses and checks a whole file. On error the eigenspace is left unloaded.
  Status load(Span<const std::uint8_t> bytes);
  bool loaded() const { return loaded_; }
  PcaLoadError last_error() const { return last_error_; }
  std::uint32_t training_patches() const { return training_patches_; }
  std::uint32_t training_images() const { return training_images_; }

  // out = unit(E (g - mean)): the descriptor of one gradient vector of kPcaGradientDim floats (the
  // caller normalises g to unit length first, as training did). kInvalidArgument when not loaded;
  // a projection shorter than 1e-5 (the mean itself) gives the zero descriptor and
  // kDegenerateGeometry.
  Status project(const float* gradient, Descriptor* out) const;

  const float* mean() const { return mean_; }
  float eigenvalue(std::size_t i) const { return i < kPcaOutputDim ? eigenvalues_[i] : 0.0f; }
  // Component `c` of eigenvector `i` (i < kPcaOutputDim, c < kPcaGradientDim).
  float component(std::size_t i, std::size_t c) const { return basis_[c * kPcaOutputDim + i]; }

 private:
  alignas(64) float mean_[kPcaGradientDim] = {};
  // Gradient-major: the kPcaOutputDim weights of gradient entry c are contiguous (one SIMD axpy each).
  alignas(64) float basis_[kPcaGradientDim * kPcaOutputDim] = {};
  float eigenvalues_[kPcaOutputDim] = {};
  float mean_projection_[kPcaOutputDim] = {};  // E * mean, computed by load()
  std::uint32_t training_patches_ = 0;
  std::uint32_t training_images_ = 0;
  bool loaded_ = false;
  PcaLoadError last_error_ = PcaLoadError::kNone;
};

}  // namespace hybridloc::algo
