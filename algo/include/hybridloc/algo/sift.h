// SIFT keypoints (Lowe 2004) with PCA-SIFT-36 (Ke & Sukthankar 2004) and SIFT-128 descriptors.
// Called by whoever turns camera pictures into features: the firmware's scene-feature stage (one
// SiftBuffers<kCameraMaxWidthPx, kCameraMaxHeightPx, kCameraMaxKeypoints> in static storage), the
// host simulation's rendered stereo images, hybridloc-vision and hybridloc-bench (larger buffers).
//
// Use:
//   static SiftBuffers<kCameraMaxWidthPx, kCameraMaxHeightPx, kCameraMaxKeypoints> buffers;
//   static PcaEigenspace eigenspace;            // eigenspace.load(bytes of data/pca_sift/eigenspace.bin)
//   SiftExtractor sift(buffers, &eigenspace);   // eigenspace may be null for kSift128 / kNone
//   SiftParams params;                          // defaults: Lowe's values, PCA-SIFT-36 descriptors
//   if (sift.extract(image, params) == Status::kOk)
//     for (i < sift.keypoints().size()) use sift.keypoints()[i], sift.pca36()[i] (or sift.sift128()[i])
// Results live in the buffers until the next extract(). Nothing is allocated; the buffers are the
// whole working memory (footprint_bytes()).
//
// Frames and units: keypoints are in input-image pixels, x_px right, y_px down, the centre of the
// top-left pixel at (0, 0). sigma_px is the Gaussian scale in input pixels; angle_rad is the dominant
// gradient direction in [0, 2*pi), measured from +x towards +y (clockwise on screen, y is down).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/algo/pca_sift.h"
#include "hybridloc/algo/sift_config.h"
#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct Keypoint {
  float x_px = 0.0f;  // input-image pixels
  float y_px = 0.0f;
  float sigma_px = 0.0f;      // scale: sigma of the Gaussian at the keypoint's level, input pixels
  float angle_rad = 0.0f;     // dominant orientation, [0, 2*pi)
  float response = 0.0f;      // |DoG| at the refined extremum, intensities scaled to [0, 1]
  std::uint8_t octave = 0;    // 0 = first octave (the doubled image when SiftParams::upsample)
  std::uint8_t layer = 0;     // DoG layer of the extremum in its octave, 1..S
  float layer_offset = 0.0f;  // sub-scale refinement, [-0.5, 0.5] layers
};

// Plain SIFT descriptor: 4 x 4 cells x 8 orientations, unit L2 norm after Lowe's 0.2 clamp.
struct Sift128Descriptor {
  float v[kSift128Dim] = {};
};

inline float squared_distance(const Sift128Descriptor& a, const Sift128Descriptor& b) {
  float s = 0.0f;
  for (std::size_t i = 0; i < kSift128Dim; ++i) {
    const float d = a.v[i] - b.v[i];
    s += d * d;
  }
  return s;
}

enum class DescriptorKind : std::uint8_t {
  kNone = 0,   // keypoints only
  kPcaSift36,  // algo::Descriptor (36 floats, unit norm): what the map and recognition use
  kSift128,    // Sift128Descriptor
  kBoth,       // both, for the same keypoints (measurements)
};

struct SiftParams {
  std::uint32_t scales_per_octave = 3;  // S, kSiftMinScalesPerOctave..kSiftMaxScalesPerOctave
  float sigma0_px = 1.6f;               // blur of each octave's first level, octave pixels
  float assumed_blur_px = 0.5f;         // blur the camera already has, input pixels
  // Lowe's contrast threshold on |D| at the refined extremum, expressed for S = 3 as OpenCV does:
  // a point is kept when |D| * S >= contrast_threshold (intensities in [0, 1]).
  float contrast_threshold = 0.04f;
  float edge_ratio = 10.0f;     // r of Lowe's tr^2/det < (r+1)^2/r
  std::uint32_t border_px = 5;  // extrema closer than this to an octave's edge are rejected
  bool upsample = false;        // double the image before the first octave (Lowe, OpenCV)
  // An image larger than the buffers: false = refuse (kBufferTooSmall), true = halve it until it
  // fits (the keypoints are still reported in input pixels). Counted either way.
  bool downscale_to_fit = false;
  std::uint32_t max_octaves = 0;    // 0: as many as the image allows (<= kSiftMaxOctaves)
  std::uint32_t max_keypoints = 0;  // 0: the buffers' capacity; the strongest are kept
  DescriptorKind descriptor = DescriptorKind::kPcaSift36;

  // kInvalidArgument for values outside the documented ranges.
  Status validate() const;
};

// What one extract() saw. images_refused and images_downscaled count over the extractor's life.
struct SiftCounters {
  std::uint32_t extrema = 0;            // scale-space extrema above the preliminary threshold
  std::uint32_t rejected_unstable = 0;  // refinement did not converge or left the octave
  std::uint32_t rejected_contrast = 0;  // |D| below the contrast threshold after refinement
  std::uint32_t rejected_edge = 0;      // principal-curvature ratio above edge_ratio
  std::uint32_t rejected_border = 0;    // too close to the octave's edge (incl. after refinement)
  std::uint32_t keypoints_found = 0;    // accepted keypoints (one per orientation), before the cap
  std::uint32_t dropped_by_cap = 0;     // weakest keypoints dropped to stay within the cap
  std::uint32_t octaves = 0;            // octaves built
  std::uint32_t images_refused = 0;     // lifetime: images refused (too big, empty, bad params)
  std::uint32_t images_downscaled = 0;  // lifetime: images halved to fit (downscale_to_fit)
};

// Size-erased workspace: spans over storage owned by a SiftBuffers<...>. The scale space holds one
// octave at a time (S + 3 Gaussian levels of the first octave's size; later octaves reuse it).
class SiftBuffersRef {
 public:
  SiftBuffersRef(const SiftBuffersRef&) = delete;
  SiftBuffersRef& operator=(const SiftBuffersRef&) = delete;

  // Largest first octave: the input image, or twice its width and height with upsample.
  std::uint32_t capacity_width_px() const { return capacity_width_px_; }
  std::uint32_t capacity_height_px() const { return capacity_height_px_; }
  std::size_t capacity_keypoints() const { return keypoints_.size(); }
  // Bytes of every buffer this workspace owns (scale space, rows, keypoints, descriptors).
  std::size_t footprint_bytes() const {
    return levels_.size() * sizeof(float) + row_.size() * sizeof(float) +
           keypoints_.size() * sizeof(Keypoint) + pca36_.size() * sizeof(Descriptor) +
           sift128_.size() * sizeof(Sift128Descriptor);
  }

 protected:
  SiftBuffersRef(Span<float> levels, Span<float> row, Span<Keypoint> keypoints, Span<Descriptor> pca36,
                 Span<Sift128Descriptor> sift128, std::uint32_t capacity_width_px,
                 std::uint32_t capacity_height_px)
      : levels_(levels),
        row_(row),
        keypoints_(keypoints),
        pca36_(pca36),
        sift128_(sift128),
        capacity_width_px_(capacity_width_px),
        capacity_height_px_(capacity_height_px) {}
  ~SiftBuffersRef() = default;

 private:
  friend class SiftExtractor;
  friend struct SiftPipeline;
  Span<float> levels_;  // (kSiftMaxScalesPerOctave + 3) levels of capacity_width x capacity_height
  Span<float> row_;     // one padded row for the separable blur, two rows for the detector
  Span<Keypoint> keypoints_;
  Span<Descriptor> pca36_;
  Span<Sift128Descriptor> sift128_;
  std::uint32_t capacity_width_px_;
  std::uint32_t capacity_height_px_;
};

// The storage itself. MaxWidthPx x MaxHeightPx is the largest first octave (with upsample, twice the
// input's sides). Big: put it in static storage (firmware) or allocate it once (host tools).
template <std::size_t MaxWidthPx, std::size_t MaxHeightPx, std::size_t MaxKeypoints>
class SiftBuffers : public SiftBuffersRef {
  static_assert(MaxWidthPx >= kSiftMinOctaveSidePx && MaxHeightPx >= kSiftMinOctaveSidePx,
                "the buffers must hold at least one octave");
  static_assert(MaxWidthPx <= 16384 && MaxHeightPx <= 16384, "octave sides are limited to 16384 px");
  static_assert(MaxKeypoints > 0 && MaxKeypoints <= 65535, "keypoint indices are 16-bit");

 public:
  static constexpr std::size_t kLevelPx = MaxWidthPx * MaxHeightPx;
  static constexpr std::size_t kLevels = kSiftMaxScalesPerOctave + 3;
  // One padded row for the blur, or two rows for the extremum prefilter.
  static constexpr std::size_t kRowFloats = 2 * MaxWidthPx + 2 * kSiftMaxKernelRadiusPx;

  SiftBuffers()
      : SiftBuffersRef(Span<float>(levels_storage_, kLevels * kLevelPx),
                       Span<float>(row_storage_, kRowFloats), Span<Keypoint>(keypoint_storage_, MaxKeypoints),
                       Span<Descriptor>(pca_storage_, MaxKeypoints),
                       Span<Sift128Descriptor>(sift_storage_, MaxKeypoints),
                       static_cast<std::uint32_t>(MaxWidthPx), static_cast<std::uint32_t>(MaxHeightPx)) {}

 private:
  alignas(64) float levels_storage_[kLevels * kLevelPx];
  alignas(64) float row_storage_[kRowFloats];
  Keypoint keypoint_storage_[MaxKeypoints];
  Descriptor pca_storage_[MaxKeypoints];
  Sift128Descriptor sift_storage_[MaxKeypoints];
};

// The robot camera's workspace type (one per eye that extracts concurrently).
using CameraSiftBuffers = SiftBuffers<kCameraMaxWidthPx, kCameraMaxHeightPx, kCameraMaxKeypoints>;

class SiftExtractor {
 public:
  // eigenspace: needed (and loaded) for kPcaSift36 / kBoth; may be null otherwise.
  explicit SiftExtractor(SiftBuffersRef& buffers, const PcaEigenspace* eigenspace = nullptr)
      : buffers_(buffers), eigenspace_(eigenspace) {}

  // Keypoints and descriptors of `image` (8-bit gray). Errors, each counted in images_refused and
  // clearing the previous results: kInvalidArgument (params out of range, or PCA-SIFT asked without a
  // loaded eigenspace), kEmptyInput (no pixels, or smaller than one octave), kBufferTooSmall (first
  // octave larger than the buffers and downscale_to_fit is false).
  Status extract(const GrayImageRef& image, const SiftParams& params);

  // Results of the last extract(), in detection order (octave by octave), at most the cap.
  Span<const Keypoint> keypoints() const { return Span<const Keypoint>(buffers_.keypoints_.data(), count_); }
  // Valid when the last call asked for them (else empty).
  Span<const Descriptor> pca36() const {
    return has_pca_ ? Span<const Descriptor>(buffers_.pca36_.data(), count_) : Span<const Descriptor>();
  }
  Span<const Sift128Descriptor> sift128() const {
    return has_sift_ ? Span<const Sift128Descriptor>(buffers_.sift128_.data(), count_)
                     : Span<const Sift128Descriptor>();
  }
  const SiftCounters& counters() const { return counters_; }

  // For the eigenspace trainer (tools/train_pca): when set, extract() hands every keypoint that gets a
  // slot (a later, stronger one may still replace it under the cap) with its
  // PCA-SIFT gradient vector (kPcaGradientDim floats, unit norm) to `sink`, whatever the descriptor
  // kind, without needing an eigenspace. Null (the default) turns it off.
  using GradientSink = void (*)(void* user, const Keypoint& keypoint, const float* gradient);
  void set_gradient_sink(GradientSink sink, void* user) {
    gradient_sink_ = sink;
    gradient_user_ = user;
  }

 private:
  friend struct SiftPipeline;  // sift.cpp

  SiftBuffersRef& buffers_;
  const PcaEigenspace* eigenspace_;
  SiftCounters counters_;
  std::size_t count_ = 0;
  bool has_pca_ = false;
  bool has_sift_ = false;
  GradientSink gradient_sink_ = nullptr;
  void* gradient_user_ = nullptr;
};

}  // namespace hybridloc::algo
