// Spectral matching of correspondences (Leordeanu & Hebert 2005), see
// docs/recognition.md for the affinity function, the greedy selection and the
// consistency pass.
#include <algorithm>
#include <cmath>

#include "hybridloc/algo/eigen.h"
#include "hybridloc/algo/recognition.h"

namespace hybridloc::algo {

namespace {

// Power iteration stops when the normalized vector moves less than this (L2).
constexpr float kPowerTolerance = 1e-5f;

bool test_bit(const std::uint64_t* bits, std::size_t i) {
  return ((bits[i >> 6] >> (i & 63u)) & 1u) != 0;
}
void set_bit(std::uint64_t* bits, std::size_t i) {
  bits[i >> 6] |= std::uint64_t{1} << (i & 63u);
}
void clear_bit(std::uint64_t* bits, std::size_t i) {
  bits[i >> 6] &= ~(std::uint64_t{1} << (i & 63u));
}

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

// Depth noise of one stereo point at range r: sigma = k * (r / 1 m)^2; returns sigma^2.
float depth_variance_mm2(float x, float y, float z, float sigma_at_1m_mm) {
  const float r2_m2 = (x * x + y * y + z * z) * 1e-6f;
  const float sigma_mm = sigma_at_1m_mm * r2_m2;
  return sigma_mm * sigma_mm;
}

}  // namespace

Status SpectralMatcher::match(Span<const Point3> points_a, Span<const Point3> points_b,
                              Span<const Correspondence> candidates, const RecognitionConfig& config,
                              VectorRef<std::uint16_t>& kept) {
  kept.clear();
  HL_TRY(validate_recognition_config(config));
  if (candidates.empty()) return Status::kEmptyInput;
  if (candidates.size() > kMaxCorrespondences) return Status::kCapacityExceeded;
  const std::size_t n = candidates.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Correspondence& c = candidates[i];
    if (c.a >= points_a.size() || c.b >= points_b.size()) return Status::kOutOfRange;
    if (!std::isfinite(c.score)) return Status::kNonFiniteInput;
    if (c.score <= 0.0f) return Status::kInvalidArgument;
    const Point3& pa = points_a[c.a];
    const Point3& pb = points_b[c.b];
    if (!is_finite(pa) || !is_finite(pb)) return Status::kNonFiniteInput;
    ax_[i] = pa.x_mm;
    ay_[i] = pa.y_mm;
    az_[i] = pa.z_mm;
    bx_[i] = pb.x_mm;
    by_[i] = pb.y_mm;
    bz_[i] = pb.z_mm;
    depth_var_mm2_[i] = depth_variance_mm2(pa.x_mm, pa.y_mm, pa.z_mm, config.depth_sigma_mm_at_1m) +
                        depth_variance_mm2(pb.x_mm, pb.y_mm, pb.z_mm, config.depth_sigma_mm_at_1m);
    ia_[i] = c.a;
    ib_[i] = c.b;
    affinity_[i * n + i] = c.score;
  }

  build_affinity(n, config);
  principal_eigenvector(n, config.power_iterations);
  std::size_t accepted = greedy_select(n, config.min_eigen_fraction);
  accepted = consistency_pass(accepted, n);

  // Kept candidates in ascending index order.
  for (std::size_t i = 0; i < n; ++i) state_[i] = 0;
  for (std::size_t k = 0; k < accepted; ++k) state_[accepted_[k]] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (state_[i] == 1 && kept.push_back(static_cast<std::uint16_t>(i)) != Status::kOk) {
      kept.clear();
      return Status::kBufferTooSmall;
    }
  }
  return Status::kOk;
}

// Off-diagonal affinities, upper triangle computed and mirrored. For candidates
// i, j with scene distance d_a and model distance d_b:
//   0                                  if they share a scene or a model point,
//   0                                  if d_a and d_b are both < min_pair_distance,
//   0                                  if |d_a - d_b| > g * s_ij,
//   exp(-(d_a - d_b)^2 / (2 s_ij^2))   otherwise,
// with s_ij^2 = pair_sigma^2 + depth variance of the four points, g = pair_max_diff / pair_sigma.
void SpectralMatcher::build_affinity(std::size_t n, const RecognitionConfig& config) {
  const float sigma0_mm2 = config.pair_sigma_mm * config.pair_sigma_mm;
  const float gate_sigmas = config.pair_max_diff_mm / config.pair_sigma_mm;
  const float min_weight = std::exp(-0.5f * gate_sigmas * gate_sigmas);
  const float min_pair_mm2 = config.min_pair_distance_mm * config.min_pair_distance_mm;
  for (std::size_t w = 0; w < (n * n + 63) / 64; ++w) close_[w] = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t count = n - 1 - i;
    const float axi = ax_[i], ayi = ay_[i], azi = az_[i];
    const float bxi = bx_[i], byi = by_[i], bzi = bz_[i];
    const float var_i = sigma0_mm2 + depth_var_mm2_[i];
    const float* ax = ax_ + i + 1;
    const float* ay = ay_ + i + 1;
    const float* az = az_ + i + 1;
    const float* bx = bx_ + i + 1;
    const float* by = by_ + i + 1;
    const float* bz = bz_ + i + 1;
    const float* var = depth_var_mm2_ + i + 1;
    for (std::size_t k = 0; k < count; ++k) {
      const float dxa = ax[k] - axi, dya = ay[k] - ayi, dza = az[k] - azi;
      const float dxb = bx[k] - bxi, dyb = by[k] - byi, dzb = bz[k] - bzi;
      row_a_mm2_[k] = dxa * dxa + dya * dya + dza * dza;
      row_b_mm2_[k] = dxb * dxb + dyb * dyb + dzb * dzb;
      row_w_[k] = 2.0f * (var_i + var[k]);
    }
    // sqrt and exp through Eigen's packet math: vectorized on SSE and NEON.
    const ConstArrayMap da2(row_a_mm2_, static_cast<Eigen::Index>(count));
    const ConstArrayMap db2(row_b_mm2_, static_cast<Eigen::Index>(count));
    ArrayMap w(row_w_, static_cast<Eigen::Index>(count));
    w = (-(da2.sqrt() - db2.sqrt()).square() / w).exp();

    float* row = affinity_ + i * n;
    const std::uint16_t a = ia_[i], b = ib_[i];
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t j = i + 1 + k;
      float v = row_w_[k];
      if (ia_[j] == a || ib_[j] == b) v = 0.0f;  // conflict: not one-to-one
      if (v < min_weight) v = 0.0f;              // outside the gate
      if (row_a_mm2_[k] < min_pair_mm2 && row_b_mm2_[k] < min_pair_mm2) {
        v = 0.0f;  // no evidence either way
        set_bit(close_, i * n + j);
        set_bit(close_, j * n + i);
      }
      row[j] = v;
    }
  }
  // Mirror the upper triangle in 16 x 16 tiles (column writes stay in cache).
  constexpr std::size_t kTile = 16;
  for (std::size_t ib = 0; ib < n; ib += kTile) {
    const std::size_t ie = ib + kTile < n ? ib + kTile : n;
    for (std::size_t jb = ib; jb < n; jb += kTile) {
      const std::size_t je = jb + kTile < n ? jb + kTile : n;
      for (std::size_t i = ib; i < ie; ++i) {
        for (std::size_t j = (jb > i + 1 ? jb : i + 1); j < je; ++j)
          affinity_[j * n + i] = affinity_[i * n + j];
      }
    }
  }
}

// Principal eigenvector of the non-negative symmetric affinity matrix by power
// iteration from the uniform vector; result in eigen_.
void SpectralMatcher::principal_eigenvector(std::size_t n, int iterations) {
  const Eigen::Index size = static_cast<Eigen::Index>(n);
  ArrayMap x(eigen_, size);
  ArrayMap y(scratch_, size);
  x.setConstant(1.0f / std::sqrt(static_cast<float>(n)));
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      y(static_cast<Eigen::Index>(i)) = (ConstArrayMap(affinity_ + i * n, size) * x).sum();
    }
    const float norm = std::sqrt(y.square().sum());
    if (!(norm > 0.0f)) return;  // cannot happen with positive scores; keep x
    y /= norm;
    const float moved2 = (y - x).square().sum();
    x = y;
    if (moved2 < kPowerTolerance * kPowerTolerance) return;
  }
}

// Leordeanu & Hebert's greedy discretization: accept the largest remaining
// eigenvector entry, reject every candidate sharing its scene or model point,
// repeat while the entry is at least min_eigen_fraction of the largest. Done as
// one pass over the candidates in descending order, skipping conflicted ones.
std::size_t SpectralMatcher::greedy_select(std::size_t n, float min_eigen_fraction) {
  for (std::size_t i = 0; i < n; ++i) order_[i] = static_cast<std::uint16_t>(i);
  const float* x = eigen_;
  std::sort(order_, order_ + n,
            [x](std::uint16_t p, std::uint16_t q) { return x[p] > x[q] || (x[p] == x[q] && p < q); });
  const float threshold = min_eigen_fraction * x[order_[0]];
  std::size_t accepted = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint16_t i = order_[k];
    if (!(x[i] > 0.0f) || x[i] < threshold) break;
    const std::uint16_t a = ia_[i], b = ib_[i];
    if (test_bit(used_a_, a) || test_bit(used_b_, b)) continue;
    set_bit(used_a_, a);
    set_bit(used_b_, b);
    accepted_[accepted++] = i;
  }
  for (std::size_t k = 0; k < accepted; ++k) {  // leave the bit sets clear for the next call
    clear_bit(used_a_, ia_[accepted_[k]]);
    clear_bit(used_b_, ib_[accepted_[k]]);
  }
  return accepted;
}

SpectralMatcher::Pair SpectralMatcher::relation(std::size_t i, std::size_t j, std::size_t n) const {
  if (test_bit(close_, i * n + j)) return Pair::kNeutral;
  return affinity_[i * n + j] > 0.0f ? Pair::kAgree : Pair::kDisagree;
}

// Final consistency pass: among the accepted candidates, a pair agrees when its
// affinity is non-zero (inside the gate), is neutral when both of its distances
// are below min_pair_distance, and disagrees otherwise. Repeatedly drop the
// candidate with the smallest fraction of agreeing informative pairs (ties: the
// smaller eigenvector entry) while that fraction is below one half. Candidates
// with no informative pair stay. Compacts accepted_ and returns the new count.
std::size_t SpectralMatcher::consistency_pass(std::size_t accepted, std::size_t n) {
  for (std::size_t p = 0; p < accepted; ++p) {
    agree_[p] = 0;
    informative_[p] = 0;
  }
  for (std::size_t p = 0; p < accepted; ++p) {
    for (std::size_t q = p + 1; q < accepted; ++q) {
      const Pair r = relation(accepted_[p], accepted_[q], n);
      if (r == Pair::kNeutral) continue;
      ++informative_[p];
      ++informative_[q];
      if (r == Pair::kAgree) {
        ++agree_[p];
        ++agree_[q];
      }
    }
  }
  std::size_t alive = accepted;
  while (alive > 1) {
    std::size_t worst = alive;
    for (std::size_t p = 0; p < alive; ++p) {
      if (informative_[p] == 0) continue;
      if (worst == alive) {
        worst = p;
        continue;
      }
      // agree_p / inf_p < agree_w / inf_w, without division.
      const std::uint32_t lhs = static_cast<std::uint32_t>(agree_[p]) * informative_[worst];
      const std::uint32_t rhs = static_cast<std::uint32_t>(agree_[worst]) * informative_[p];
      if (lhs < rhs || (lhs == rhs && eigen_[accepted_[p]] < eigen_[accepted_[worst]])) worst = p;
    }
    if (worst == alive || 2u * agree_[worst] >= informative_[worst]) break;
    // Remove `worst`: update the others' counts, then close the gap.
    for (std::size_t q = 0; q < alive; ++q) {
      if (q == worst) continue;
      const Pair r = relation(accepted_[worst], accepted_[q], n);
      if (r == Pair::kNeutral) continue;
      --informative_[q];
      if (r == Pair::kAgree) --agree_[q];
    }
    for (std::size_t q = worst + 1; q < alive; ++q) {
      accepted_[q - 1] = accepted_[q];
      agree_[q - 1] = agree_[q];
      informative_[q - 1] = informative_[q];
    }
    --alive;
  }
  return alive;
}

}  // namespace hybridloc::algo
