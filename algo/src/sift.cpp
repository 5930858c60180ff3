// SiftExtractor (see sift.h): the scale space octave by octave, extrema of the difference of
// Gaussians with sub-pixel and sub-scale refinement, contrast and edge rejection, dominant
// orientations, descriptors, and the per-image keypoint cap that keeps the strongest.
//
// DoG levels are not stored: D_l = G_{l+1} - G_l is formed where it is read (one subtraction per
// read), so an octave needs only its S + 3 Gaussian levels. Most pixels fail the preliminary
// threshold, tested on a DoG row computed with Eigen arrays.
#include "hybridloc/algo/sift.h"

#include <cmath>

#include "hybridloc/algo/eigen.h"
#include "sift_descriptors.h"
#include "sift_image_ops.h"

namespace hybridloc::algo {

Status SiftParams::validate() const {
  if (scales_per_octave < kSiftMinScalesPerOctave || scales_per_octave > kSiftMaxScalesPerOctave)
    return Status::kInvalidArgument;
  if (!(sigma0_px >= 0.5f && sigma0_px <= 2.5f)) return Status::kInvalidArgument;
  if (!(assumed_blur_px >= 0.0f && assumed_blur_px < sigma0_px)) return Status::kInvalidArgument;
  if (!(contrast_threshold >= 0.0f && contrast_threshold < 1.0f)) return Status::kInvalidArgument;
  if (!(edge_ratio >= 1.0f && edge_ratio <= 1000.0f)) return Status::kInvalidArgument;
  if (border_px < 1 || border_px > 64) return Status::kInvalidArgument;
  if (max_octaves > kSiftMaxOctaves) return Status::kInvalidArgument;
  if (descriptor != DescriptorKind::kNone && descriptor != DescriptorKind::kPcaSift36 &&
      descriptor != DescriptorKind::kSift128 && descriptor != DescriptorKind::kBoth)
    return Status::kInvalidArgument;
  return Status::kOk;
}

// The work of one extract() call; lives on the stack of extract().
struct SiftPipeline {
  SiftExtractor& ex;
  const SiftParams& p;
  SiftBuffersRef& b;
  std::size_t level_px;  // floats per level slot
  std::size_t cap = 0;
  std::size_t min_index = 0;
  bool min_valid = false;
  float base_scale = 1.0f;   // input px per first-octave px
  float base_offset = 0.0f;  // input position of first-octave pixel 0
  std::uint32_t width = 0;   // current octave
  std::uint32_t height = 0;
  float sigma_total[kSiftMaxScalesPerOctave + 3] = {};
  alignas(16) float gradient[kPcaGradientDim];

  SiftPipeline(SiftExtractor& e, const SiftParams& params)
      : ex(e),
        p(params),
        b(e.buffers_),
        level_px(static_cast<std::size_t>(b.capacity_width_px_) * b.capacity_height_px_) {}

  detail::FloatImage level(std::uint32_t i) const {
    detail::FloatImage img;
    img.data = b.levels_.data() + i * level_px;
    img.width_px = width;
    img.height_px = height;
    return img;
  }

  void build_octave(std::uint32_t octave) {
    const std::uint32_t s = p.scales_per_octave;
    if (octave > 0) {
      detail::FloatImage src = level(s);
      detail::FloatImage dst = level(0);
      detail::decimate2(src, &dst);
      width = dst.width_px;
      height = dst.height_px;
    }
    for (std::uint32_t i = 1; i < s + 3; ++i) {
      const float diff = std::sqrt(sigma_total[i] * sigma_total[i] - sigma_total[i - 1] * sigma_total[i - 1]);
      detail::FloatImage dst = level(i);
      detail::gaussian_blur(level(i - 1), diff, b.row_.data(), &dst);
    }
  }

  // Index of the slot for a new keypoint of `response`, or false when it is dropped by the cap.
  bool take_slot(float response, std::size_t* slot) {
    if (ex.count_ < cap) {
      *slot = ex.count_++;
      return true;
    }
    ++ex.counters_.dropped_by_cap;
    if (!min_valid) {
      min_index = 0;
      for (std::size_t i = 1; i < ex.count_; ++i)
        if (b.keypoints_[i].response < b.keypoints_[min_index].response) min_index = i;
      min_valid = true;
    }
    if (response <= b.keypoints_[min_index].response) return false;
    *slot = min_index;
    min_valid = false;
    return true;
  }

  void emit(std::uint32_t octave, std::uint32_t layer, float x_oct, float y_oct, float layer_offset,
            float response) {
    const std::uint32_t s = p.scales_per_octave;
    const float sigma_oct =
        p.sigma0_px * std::exp2((static_cast<float>(layer) + layer_offset) / static_cast<float>(s));
    const detail::FloatImage g = level(layer);
    float angles[kSiftMaxOrientationsPerPoint];
    const std::uint32_t n =
        detail::dominant_orientations(g, x_oct, y_oct, sigma_oct, angles, kSiftMaxOrientationsPerPoint);
    const float octave_scale = std::ldexp(1.0f, static_cast<int>(octave)) * base_scale;
    for (std::uint32_t k = 0; k < n; ++k) {
      ++ex.counters_.keypoints_found;
      std::size_t slot = 0;
      if (!take_slot(response, &slot)) continue;
      Keypoint& kp = b.keypoints_[slot];
      kp.x_px = x_oct * octave_scale + base_offset;
      kp.y_px = y_oct * octave_scale + base_offset;
      kp.sigma_px = sigma_oct * octave_scale;
      kp.angle_rad = angles[k];
      kp.response = response;
      kp.octave = static_cast<std::uint8_t>(octave);
      kp.layer = static_cast<std::uint8_t>(layer);
      kp.layer_offset = layer_offset;
      if (ex.has_sift_) detail::sift128_descriptor(g, x_oct, y_oct, sigma_oct, angles[k], &b.sift128_[slot]);
      if (ex.has_pca_ || ex.gradient_sink_ != nullptr) {
        detail::pca_gradient_vector(g, x_oct, y_oct, sigma_oct, angles[k], gradient);
        // A flat patch projects to the zero descriptor: kept (it matches nothing well).
        if (ex.has_pca_) (void)ex.eigenspace_->project(gradient, &b.pca36_[slot]);
        if (ex.gradient_sink_ != nullptr) ex.gradient_sink_(ex.gradient_user_, kp, gradient);
      }
    }
  }

  // DoG of layer l at flat index i of the current octave.
  float dog(const float* const* g, std::uint32_t l, std::size_t i) const { return g[l + 1][i] - g[l][i]; }

  // v (the DoG at i, layer l) is >= (v > 0) or <= (v < 0) its 26 neighbours. The in-layer
  // neighbours, cheapest and most often decisive, are tested first.
  bool is_extremum(const float* const* g, std::uint32_t l, std::size_t i, float v) const {
    const std::size_t w = width;
    const std::size_t ring[8] = {i - 1, i + 1, i - w, i + w, i - w - 1, i - w + 1, i + w - 1, i + w + 1};
    const float* lo = g[l];
    const float* hi = g[l + 1];
    if (v > 0.0f) {
      for (std::size_t o : ring)
        if (hi[o] - lo[o] > v) return false;
      for (std::uint32_t dl = 0; dl < 3; dl += 2) {
        if (dog(g, l + dl - 1, i) > v) return false;
        for (std::size_t o : ring)
          if (dog(g, l + dl - 1, o) > v) return false;
      }
    } else {
      for (std::size_t o : ring)
        if (hi[o] - lo[o] < v) return false;
      for (std::uint32_t dl = 0; dl < 3; dl += 2) {
        if (dog(g, l + dl - 1, i) < v) return false;
        for (std::size_t o : ring)
          if (dog(g, l + dl - 1, o) < v) return false;
      }
    }
    return true;
  }

  // Lowe's refinement by a quadratic fit, up to 5 steps; then contrast and edge tests.
  void refine_and_emit(const float* const* g, std::uint32_t octave, std::uint32_t layer, std::uint32_t x0,
                       std::uint32_t y0) {
    const std::uint32_t s = p.scales_per_octave;
    const std::int64_t w = width;
    const std::int64_t border = p.border_px;
    std::int64_t xi = x0, yi = y0, li = layer;
    float ox = 0.0f, oy = 0.0f, os = 0.0f;
    float gx = 0.0f, gy = 0.0f, gs = 0.0f, dxx = 0.0f, dyy = 0.0f, dxy = 0.0f, c = 0.0f;
    bool converged = false;
    for (int step = 0; step < 5; ++step) {
      const std::size_t i = static_cast<std::size_t>(yi * w + xi);
      const std::uint32_t l = static_cast<std::uint32_t>(li);
      const std::size_t uw = static_cast<std::size_t>(w);
      c = dog(g, l, i);
      gx = 0.5f * (dog(g, l, i + 1) - dog(g, l, i - 1));
      gy = 0.5f * (dog(g, l, i + uw) - dog(g, l, i - uw));
      gs = 0.5f * (dog(g, l + 1, i) - dog(g, l - 1, i));
      dxx = dog(g, l, i + 1) + dog(g, l, i - 1) - 2.0f * c;
      dyy = dog(g, l, i + uw) + dog(g, l, i - uw) - 2.0f * c;
      const float dss = dog(g, l + 1, i) + dog(g, l - 1, i) - 2.0f * c;
      dxy = 0.25f *
            (dog(g, l, i + uw + 1) - dog(g, l, i + uw - 1) - dog(g, l, i - uw + 1) + dog(g, l, i - uw - 1));
      const float dxs =
          0.25f * (dog(g, l + 1, i + 1) - dog(g, l + 1, i - 1) - dog(g, l - 1, i + 1) + dog(g, l - 1, i - 1));
      const float dys = 0.25f * (dog(g, l + 1, i + uw) - dog(g, l + 1, i - uw) - dog(g, l - 1, i + uw) +
                                 dog(g, l - 1, i - uw));
      // Solve H * offset = -gradient by the adjugate (H symmetric).
      const float a00 = dyy * dss - dys * dys, a01 = dxs * dys - dxy * dss, a02 = dxy * dys - dxs * dyy;
      const float a11 = dxx * dss - dxs * dxs, a12 = dxy * dxs - dxx * dys, a22 = dxx * dyy - dxy * dxy;
      const float det = dxx * a00 + dxy * a01 + dxs * a02;
      if (!(std::fabs(det) > 1e-30f)) {
        ++ex.counters_.rejected_unstable;
        return;
      }
      const float inv = 1.0f / det;
      ox = -(a00 * gx + a01 * gy + a02 * gs) * inv;
      oy = -(a01 * gx + a11 * gy + a12 * gs) * inv;
      os = -(a02 * gx + a12 * gy + a22 * gs) * inv;
      if (std::fabs(ox) < 0.5f && std::fabs(oy) < 0.5f && std::fabs(os) < 0.5f) {
        converged = true;
        break;
      }
      if (!(std::fabs(ox) < 1e4f && std::fabs(oy) < 1e4f && std::fabs(os) < 1e4f)) {
        ++ex.counters_.rejected_unstable;
        return;
      }
      xi += static_cast<std::int64_t>(std::floor(ox + 0.5f));
      yi += static_cast<std::int64_t>(std::floor(oy + 0.5f));
      li += static_cast<std::int64_t>(std::floor(os + 0.5f));
      if (li < 1 || li > static_cast<std::int64_t>(s)) {
        ++ex.counters_.rejected_unstable;
        return;
      }
      if (xi < border || xi >= w - border || yi < border ||
          yi >= static_cast<std::int64_t>(height) - border) {
        ++ex.counters_.rejected_border;
        return;
      }
    }
    if (!converged) {
      ++ex.counters_.rejected_unstable;
      return;
    }
    const float contrast = c + 0.5f * (gx * ox + gy * oy + gs * os);
    if (std::fabs(contrast) * static_cast<float>(s) < p.contrast_threshold) {
      ++ex.counters_.rejected_contrast;
      return;
    }
    const float trace = dxx + dyy;
    const float det2 = dxx * dyy - dxy * dxy;
    const float r = p.edge_ratio;
    if (det2 <= 0.0f || trace * trace * r >= (r + 1.0f) * (r + 1.0f) * det2) {
      ++ex.counters_.rejected_edge;
      return;
    }
    emit(octave, static_cast<std::uint32_t>(li), static_cast<float>(xi) + ox, static_cast<float>(yi) + oy, os,
         std::fabs(contrast));
  }

  void detect(std::uint32_t octave) {
    const std::uint32_t s = p.scales_per_octave;
    const float* g[kSiftMaxScalesPerOctave + 3];
    for (std::uint32_t i = 0; i < s + 3; ++i) g[i] = level(i).data;
    const float threshold = 0.5f * p.contrast_threshold / static_cast<float>(s);
    const std::uint32_t border = p.border_px;
    if (width <= 2 * border || height <= 2 * border) return;
    // Two rows of scratch: the signed DoG row and the prefilter (>= 0 marks a candidate).
    float* dog_row = b.row_.data();
    float* pre = b.row_.data() + width;
    const Eigen::Index n = static_cast<Eigen::Index>(width);
    const Eigen::Index inner = n - 2;
    using Row = Eigen::Map<Eigen::ArrayXf>;
    using ConstRow = Eigen::Map<const Eigen::ArrayXf>;
    for (std::uint32_t l = 1; l <= s; ++l) {
      for (std::uint32_t y = border; y < height - border; ++y) {
        const std::size_t base = static_cast<std::size_t>(y) * width;
        Row(dog_row, n) = ConstRow(g[l + 1] + base, n) - ConstRow(g[l] + base, n);
        // Vectorized prefilter: |D| above the threshold and an extremum along the row
        // ((c - left) * (c - right) >= 0); the full 26-neighbour test follows for the few left.
        const ConstRow c(dog_row + 1, inner);
        Row(pre + 1, inner) =
            ((c - ConstRow(dog_row, inner)) * (c - ConstRow(dog_row + 2, inner))).min(c.abs() - threshold);
        for (std::uint32_t x = border; x < width - border; ++x) {
          if (!(pre[x] > 0.0f)) continue;
          const std::size_t i = base + x;
          if (!is_extremum(g, l, i, dog_row[x])) continue;
          ++ex.counters_.extrema;
          refine_and_emit(g, octave, l, x, y);
        }
      }
    }
  }
};

Status SiftExtractor::extract(const GrayImageRef& image, const SiftParams& params) {
  count_ = 0;
  has_pca_ = false;
  has_sift_ = false;
  const std::uint32_t refused = counters_.images_refused;
  const std::uint32_t downscaled = counters_.images_downscaled;
  counters_ = SiftCounters();
  counters_.images_refused = refused;
  counters_.images_downscaled = downscaled;
  auto refuse = [this](Status s) {
    ++counters_.images_refused;
    return s;
  };
  if (params.validate() != Status::kOk) return refuse(Status::kInvalidArgument);
  const bool want_pca =
      params.descriptor == DescriptorKind::kPcaSift36 || params.descriptor == DescriptorKind::kBoth;
  const bool want_sift =
      params.descriptor == DescriptorKind::kSift128 || params.descriptor == DescriptorKind::kBoth;
  if (want_pca && (eigenspace_ == nullptr || !eigenspace_->loaded())) return refuse(Status::kInvalidArgument);
  if (image.width_px() == 0 || image.height_px() == 0 || image.data() == nullptr)
    return refuse(Status::kEmptyInput);

  const std::uint32_t factor = params.upsample ? 2u : 1u;
  std::uint32_t halvings = 0;
  while ((image.width_px() >> halvings) * factor > buffers_.capacity_width_px_ ||
         (image.height_px() >> halvings) * factor > buffers_.capacity_height_px_) {
    if (!params.downscale_to_fit) return refuse(Status::kBufferTooSmall);
    ++halvings;
  }
  const std::uint32_t w0 = (image.width_px() >> halvings) * factor;
  const std::uint32_t h0 = (image.height_px() >> halvings) * factor;
  if (w0 < kSiftMinOctaveSidePx || h0 < kSiftMinOctaveSidePx) return refuse(Status::kEmptyInput);
  if (halvings > 0) ++counters_.images_downscaled;
  has_pca_ = want_pca;
  has_sift_ = want_sift;

  SiftPipeline run(*this, params);
  run.cap = params.max_keypoints == 0 || params.max_keypoints > buffers_.keypoints_.size()
                ? buffers_.keypoints_.size()
                : params.max_keypoints;
  const float block = static_cast<float>(1u << halvings);
  run.base_scale = block / static_cast<float>(factor);
  // Halving: first-octave pixel x covers input pixels [x b, x b + b - 1], centre x b + (b - 1) / 2.
  // Doubling: first-octave pixel x is at x / 2 - 1/4 of the (halved) image.
  run.base_offset = 0.5f * (block - 1.0f) - (params.upsample ? 0.25f * block : 0.0f);

  // First octave: the (halved, doubled) image, blurred from its own blur to sigma0.
  run.width = image.width_px() >> halvings;
  run.height = image.height_px() >> halvings;
  detail::FloatImage raw = run.level(params.upsample ? 2 : 1);
  detail::convert_and_halve(image, halvings, &raw);
  if (params.upsample) {
    detail::FloatImage up = run.level(1);
    detail::upsample2(raw, &up);
  }
  run.width = w0;
  run.height = h0;
  const float own_blur =
      halvings > 0 ? 0.5f * static_cast<float>(factor) : params.assumed_blur_px * static_cast<float>(factor);
  const float init = std::sqrt(std::fmax(params.sigma0_px * params.sigma0_px - own_blur * own_blur, 0.01f));
  {
    detail::FloatImage dst = run.level(0);
    detail::gaussian_blur(run.level(1), init, buffers_.row_.data(), &dst);
  }
  const std::uint32_t s = params.scales_per_octave;
  for (std::uint32_t i = 0; i < s + 3; ++i)
    run.sigma_total[i] = params.sigma0_px * std::exp2(static_cast<float>(i) / static_cast<float>(s));

  const std::uint32_t min_side =
      2 * params.border_px + 3 > kSiftMinOctaveSidePx ? 2 * params.border_px + 3 : kSiftMinOctaveSidePx;
  const std::uint32_t max_octaves = params.max_octaves == 0 ? kSiftMaxOctaves : params.max_octaves;
  for (std::uint32_t octave = 0; octave < max_octaves; ++octave) {
    if ((w0 >> octave) < min_side || (h0 >> octave) < min_side) break;
    run.build_octave(octave);
    ++counters_.octaves;
    run.detect(octave);
  }
  return Status::kOk;
}

}  // namespace hybridloc::algo
