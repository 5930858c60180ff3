// PcaEigenspace (see pca_sift.h): parsing and checking the eigenspace file, and the projection of a
// gradient vector onto it (one fixed-size 36-float SIMD axpy per gradient entry).
#include "hybridloc/algo/pca_sift.h"

#include <cmath>
#include <cstring>

#include "hybridloc/algo/eigen.h"

namespace hybridloc::algo {

namespace {

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

float read_f32(const std::uint8_t* p) {
  const std::uint32_t bits = read_u32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

using Proj = Eigen::Array<float, static_cast<int>(kPcaOutputDim), 1>;

}  // namespace

const char* pca_load_error_message(PcaLoadError e) {
  switch (e) {
    case PcaLoadError::kNone:
      return "ok";
    case PcaLoadError::kTruncated:
      return "eigenspace file is truncated";
    case PcaLoadError::kTrailingBytes:
      return "eigenspace file has bytes after its checksum";
    case PcaLoadError::kBadMagic:
      return "not an eigenspace file (bad magic)";
    case PcaLoadError::kUnsupportedVersion:
      return "unsupported eigenspace file version";
    case PcaLoadError::kDimensionMismatch:
      return "eigenspace dimensions differ from this build's PCA-SIFT patch";
    case PcaLoadError::kChecksumMismatch:
      return "eigenspace file checksum mismatch";
    case PcaLoadError::kNonFinite:
      return "eigenspace file holds NaN or infinity";
  }
  return "unknown eigenspace error";
}

std::uint32_t crc32_ieee(Span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

Status PcaEigenspace::load(Span<const std::uint8_t> bytes) {
  loaded_ = false;
  auto refuse = [this](PcaLoadError e, Status s) {
    last_error_ = e;
    return s;
  };
  if (bytes.size() < kPcaFileHeaderBytes) return refuse(PcaLoadError::kTruncated, Status::kParseError);
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kPcaFileMagic, 8) != 0) return refuse(PcaLoadError::kBadMagic, Status::kParseError);
  if (read_u32(p + 8) != kPcaFileVersion)
    return refuse(PcaLoadError::kUnsupportedVersion, Status::kOutOfRange);
  if (read_u32(p + 12) != kPcaPatchSidePx || read_u32(p + 16) != kPcaGradientDim ||
      read_u32(p + 20) != kPcaOutputDim)
    return refuse(PcaLoadError::kDimensionMismatch, Status::kOutOfRange);
  if (bytes.size() < kPcaFileBytes) return refuse(PcaLoadError::kTruncated, Status::kParseError);
  if (bytes.size() > kPcaFileBytes) return refuse(PcaLoadError::kTrailingBytes, Status::kParseError);
  const std::uint32_t crc = crc32_ieee(Span<const std::uint8_t>(p, kPcaFileBytes - 4));
  if (crc != read_u32(p + kPcaFileBytes - 4))
    return refuse(PcaLoadError::kChecksumMismatch, Status::kCrcError);
  const std::uint8_t* q = p + kPcaFileHeaderBytes;
  for (std::size_t c = 0; c < kPcaGradientDim; ++c, q += 4) {
    mean_[c] = read_f32(q);
    if (!std::isfinite(mean_[c])) return refuse(PcaLoadError::kNonFinite, Status::kNonFiniteInput);
  }
  for (std::size_t i = 0; i < kPcaOutputDim; ++i)
    for (std::size_t c = 0; c < kPcaGradientDim; ++c, q += 4) {
      const float v = read_f32(q);
      if (!std::isfinite(v)) return refuse(PcaLoadError::kNonFinite, Status::kNonFiniteInput);
      basis_[c * kPcaOutputDim + i] = v;
    }
  for (std::size_t i = 0; i < kPcaOutputDim; ++i, q += 4) {
    eigenvalues_[i] = read_f32(q);
    if (!std::isfinite(eigenvalues_[i])) return refuse(PcaLoadError::kNonFinite, Status::kNonFiniteInput);
  }
  training_patches_ = read_u32(p + 24);
  training_images_ = read_u32(p + 28);
  // The mean's projection, subtracted once per descriptor instead of once per gradient entry.
  Proj mean_proj = Proj::Zero();
  for (std::size_t c = 0; c < kPcaGradientDim; ++c)
    mean_proj += Eigen::Map<const Proj>(basis_ + c * kPcaOutputDim) * mean_[c];
  for (std::size_t i = 0; i < kPcaOutputDim; ++i)
    mean_projection_[i] = mean_proj(static_cast<Eigen::Index>(i));
  last_error_ = PcaLoadError::kNone;
  loaded_ = true;
  return Status::kOk;
}

Status PcaEigenspace::project(const float* gradient, Descriptor* out) const {
  if (!loaded_ || gradient == nullptr || out == nullptr) return Status::kInvalidArgument;
  // One 36-float accumulator: nine SIMD registers on SSE (NEON: nine of 32), already nine independent
  // add chains; more accumulators would spill.
  Proj acc = Proj::Zero();
  for (std::size_t c = 0; c < kPcaGradientDim; ++c)
    acc += Eigen::Map<const Proj>(basis_ + c * kPcaOutputDim) * gradient[c];
  Proj v = acc - Eigen::Map<const Proj>(mean_projection_);
  const float norm = std::sqrt((v * v).sum());
  if (!(norm > 1e-5f)) {  // unit inputs project to ~0.1..1; rounding leaves ~1e-7
    *out = Descriptor();
    return Status::kDegenerateGeometry;
  }
  v /= norm;
  for (std::size_t i = 0; i < kPcaOutputDim; ++i) out->v[i] = v(static_cast<Eigen::Index>(i));
  return Status::kOk;
}

}  // namespace hybridloc::algo
