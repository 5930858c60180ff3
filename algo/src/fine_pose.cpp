// Fine pose: SIR particle filter over the candidate nodes (paper eq. 6-12) and,
// for kDefault, a robust Gauss-Newton refinement. Decisions: docs/fine_pose.md.
#include "hybridloc/algo/fine_pose.h"

#include <cmath>
#include <cstring>

#include "hybridloc/algo/eigen.h"
#include "hybridloc/algo/tuning.h"
#include "hybridloc/base/static_vector.h"

namespace hybridloc::algo {

namespace {

float squared(float v) {
  return v * v;
}
// Branch-free min / max / clamp (maxss, minss; fmaxnm, fminnm on aarch64).
inline float max_f(float a, float b) {
  return a > b ? a : b;
}
inline float min_f(float a, float b) {
  return a < b ? a : b;
}
inline float clamp_f(float v, float lo, float hi) {
  return min_f(max_f(v, lo), hi);
}
// max(v, 0) by arithmetic: compilers keep a branch for a comparison with the constant 0.
inline float positive_part(float v) {
  return 0.5f * (v + std::fabs(v));
}

// Bounded work whatever the angle (a subtraction loop never ends once |a| is so
// large that a - 2π == a in float).
float wrap_float(float a) {
  if (a > static_cast<float>(kPi) || a <= -static_cast<float>(kPi)) {
    a = static_cast<float>(wrap_angle_rad(static_cast<double>(a)));
  }
  return a;
}

// Squared distance from q to the layout, through the nearest-point field: point-to-line
// when the nearest point has a normal and q is not far along its line, else point-to-point.
inline float field_distance2(const NodeGridView& v, float qx, float qy, float fw_max, float fh_max,
                             const GridPoint** nearest_out) {
  float gx = (qx - v.origin_x_mm) * (1.0f / kGridCellMm);
  float gy = (qy - v.origin_y_mm) * (1.0f / kGridCellMm);
  gx = clamp_f(gx, 0.25f, fw_max);  // truncation below gives field cell 0 for everything under 1
  gy = clamp_f(gy, 0.25f, fh_max);
  const std::uint32_t idx = static_cast<std::uint32_t>(gy) * v.width + static_cast<std::uint32_t>(gx);
  const GridPoint& m = v.points[v.nearest[idx]];
  *nearest_out = &m;
  const float dx = qx - m.x_mm, dy = qy - m.y_mm;
  const float dn = m.nx * dx + m.ny * dy;
  return max_f(dn * dn, dx * dx + dy * dy - m.slack2_mm2);
}

// kDefault score of one pose: Σ max(0, 1 - d² / c²) over the points.
float field_score(const NodeGridView& v, const Point2* pts, std::uint32_t n, float x_mm, float y_mm,
                  float theta_rad, float inv_kernel2) {
  const float c = std::cos(theta_rad), s = std::sin(theta_rad);
  const float fw_max = static_cast<float>(v.width) - 1.0f;
  const float fh_max = static_cast<float>(v.height) - 1.0f;
  float acc = 0.0f;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float qx = c * pts[i].x_mm - s * pts[i].y_mm + x_mm;
    const float qy = s * pts[i].x_mm + c * pts[i].y_mm + y_mm;
    const GridPoint* m = nullptr;
    acc += positive_part(1.0f - field_distance2(v, qx, qy, fw_max, fh_max, &m) * inv_kernel2);
  }
  return acc;
}

// Fraction of points within `radius_mm` of the layout at `pose`, and the score at that radius.
float inlier_fraction(const NodeGridView& v, const Point2* pts, std::uint32_t n, const Pose2& pose,
                      float radius_mm) {
  if (n == 0) return 0.0f;
  const float c = static_cast<float>(std::cos(pose.theta_rad)),
              s = static_cast<float>(std::sin(pose.theta_rad));
  const float x = static_cast<float>(pose.x_mm), y = static_cast<float>(pose.y_mm);
  const float fw_max = static_cast<float>(v.width) - 1.0f;
  const float fh_max = static_cast<float>(v.height) - 1.0f;
  const float r2 = radius_mm * radius_mm;
  std::uint32_t inliers = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float qx = c * pts[i].x_mm - s * pts[i].y_mm + x;
    const float qy = s * pts[i].x_mm + c * pts[i].y_mm + y;
    const GridPoint* m = nullptr;
    inliers += field_distance2(v, qx, qy, fw_max, fh_max, &m) < r2 ? 1u : 0u;
  }
  return static_cast<float>(inliers) / static_cast<float>(n);
}

// Weights of eq. 8 from scores (overlap counts or likelihood scores): exp(K (S / S_max - 1)), normalized.
void relative_weights(const float* score, std::uint32_t n, float K, float* weight) {
  float best = 0.0f;
  for (std::uint32_t i = 0; i < n; ++i) best = score[i] > best ? score[i] : best;
  float sum = 0.0f;
  for (std::uint32_t i = 0; i < n; ++i) {
    weight[i] = best > 0.0f ? std::exp(K * (score[i] / best - 1.0f)) : 1.0f;
    sum += weight[i];
  }
  const float inv = 1.0f / sum;  // sum >= 1: the best sample has weight exp(0)
  for (std::uint32_t i = 0; i < n; ++i) weight[i] *= inv;
}

}  // namespace

Status paper_weights(Span<const std::uint32_t> overlap_counts, double K, Span<float> weights_out) {
  if (!(K > 0.0) || !std::isfinite(K) || weights_out.size() != overlap_counts.size()) {
    return Status::kInvalidArgument;
  }
  if (overlap_counts.empty()) return Status::kEmptyInput;
  // ω_n = N_n / ΣN, G = K / ω_max: G (ω_max - ω_n) = K (1 - N_n / N_max); the ΣN cancels.
  double total = 0.0;
  std::uint32_t best = 0;
  for (std::uint32_t c : overlap_counts) {
    total += c;
    best = c > best ? c : best;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < overlap_counts.size(); ++i) {
    double w = 1.0;
    if (best > 0) {
      const double omega = overlap_counts[i] / total, omega_max = best / total;
      const double G = K / omega_max;
      w = std::exp(-G * (omega_max - omega));
    }
    weights_out[i] = static_cast<float>(w);
    sum += w;
  }
  for (float& w : weights_out) w = static_cast<float>(w / sum);
  return Status::kOk;
}

Status FinePoseEstimator::validate(const Map& map, Span<const FineSeed> seeds,
                                   Span<const Point2> robot_scan_mm, const FinePoseConfig& config) const {
  if (!map.finalized()) return Status::kMapNotFinalized;
  if (config.samples == 0 || config.samples > kMaxParticles || config.max_iterations == 0 ||
      config.max_iterations > kMaxFineIterations) {
    return Status::kInvalidArgument;
  }
  const double params[] = {config.e_x_mm, config.e_y_mm, config.e_theta_rad, config.rho, config.default_rho};
  for (double p : params) {
    if (!(p >= 0.0) || !std::isfinite(p)) return Status::kInvalidArgument;
  }
  // Spreads beyond these are meaningless and would overflow the float samples.
  const double spread = config.rho > config.default_rho ? config.rho : config.default_rho;
  if (config.e_x_mm * spread > kMaxSeedOffsetMm || config.e_y_mm * spread > kMaxSeedOffsetMm ||
      config.e_theta_rad > kPi) {
    return Status::kInvalidArgument;
  }
  const double positive[] = {config.K, config.d_threshold_mm, config.default_K,
                             config.default_d_threshold_mm};
  for (double p : positive) {
    if (!(p > 0.0) || !std::isfinite(p)) return Status::kInvalidArgument;
  }
  if (seeds.empty()) return Status::kNoCandidates;
  if (seeds.size() > kMaxFineSeeds) return Status::kCapacityExceeded;
  for (const FineSeed& s : seeds) {
    if (s.node >= map.node_count() || s.node >= map.grids().node_count()) return Status::kOutOfRange;
    if (!is_finite(s.coarse)) return Status::kNonFiniteInput;
    if (std::fabs(s.coarse.x_mm) > kMaxSeedOffsetMm || std::fabs(s.coarse.y_mm) > kMaxSeedOffsetMm) {
      return Status::kOutOfRange;
    }
  }
  if (seeds.size() > config.samples) return Status::kInvalidArgument;  // every seed needs a sample
  if (robot_scan_mm.empty()) return Status::kEmptyInput;
  if (robot_scan_mm.size() > kMaxScanPoints) return Status::kCapacityExceeded;
  for (const Point2& p : robot_scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  return Status::kOk;
}

void FinePoseEstimator::prepare_scan(Span<const Point2> robot_scan_mm) {
  scan_count_ = 0;
  for (const Point2& p : robot_scan_mm) {
    if (squared(p.x_mm) + squared(p.y_mm) > squared(kMaxRobotRangeMm)) continue;
    scan_[scan_count_] = p;
    scan_cells_[scan_count_] = Point2{p.x_mm / kGridCellMm, p.y_mm / kGridCellMm};
    ++scan_count_;
  }
  // Evenly strided subsample for the kDefault filter (all points when they fit), ordered so that
  // its first half is itself an even subsample (used while the kernel is coarse).
  filter_count_ = scan_count_ < kMaxFilterPoints ? scan_count_ : static_cast<std::uint32_t>(kMaxFilterPoints);
  const std::uint32_t half = (filter_count_ + 1) / 2;
  for (std::uint32_t i = 0; i < filter_count_; ++i) {
    const std::uint32_t slot = (i % 2 == 0) ? i / 2 : half + i / 2;
    filter_scan_[slot] = scan_[static_cast<std::uint64_t>(i) * scan_count_ / filter_count_];
  }
}

void FinePoseEstimator::initialize(Span<const FineSeed> seeds, const FinePoseConfig& config) {
  const bool paper = config.variant == FineVariant::kPaper;
  const double rho = paper ? config.rho : config.default_rho;
  count_ = config.samples;
  current_ = 0;
  Particle* p = particles_[current_];
  const std::uint32_t base = count_ / static_cast<std::uint32_t>(seeds.size());
  const std::uint32_t extra = count_ % static_cast<std::uint32_t>(seeds.size());
  std::uint32_t n = 0;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const FineSeed& s = seeds[k];
    const std::uint32_t share = base + (k < extra ? 1u : 0u);
    for (std::uint32_t i = 0; i < share; ++i, ++n) {
      // Eq. 6: s0 = x0 + rho * B * w.
      p[n].x_mm = static_cast<float>(s.coarse.x_mm + rho * config.e_x_mm * rng_.normal());
      p[n].y_mm = static_cast<float>(s.coarse.y_mm + rho * config.e_y_mm * rng_.normal());
      p[n].theta_rad =
          static_cast<float>(wrap_angle_rad(s.coarse.theta_rad + rho * config.e_theta_rad * rng_.normal()));
      p[n].weight = 1.0f / static_cast<float>(count_);
      p[n].node = static_cast<std::uint8_t>(s.node);
    }
  }
  for (std::size_t node = 0; node < kMaxNodes; ++node) {
    spread_[node][0] = static_cast<float>(config.e_x_mm);
    spread_[node][1] = static_cast<float>(config.e_y_mm);
    spread_[node][2] = static_cast<float>(config.e_theta_rad);
  }
}

std::uint32_t FinePoseEstimator::overlap(const NodeGridView& v, float x_mm, float y_mm, float theta_rad) {
  if (++generation_ == 0) {  // wrapped: forget every old stamp
    std::memset(stamp_, 0, sizeof(stamp_));
    generation_ = 1;
  }
  const std::uint32_t gen = generation_;
  const float c = std::cos(theta_rad), s = std::sin(theta_rad);
  const float tx = (x_mm - v.origin_x_mm) / kGridCellMm, ty = (y_mm - v.origin_y_mm) / kGridCellMm;
  const float w_max = static_cast<float>(v.width), h_max = static_cast<float>(v.height);
  const std::uint32_t width = v.width, height = v.height;
  std::uint32_t hits = 0;
  for (std::uint32_t i = 0; i < scan_count_; ++i) {
    float fx = c * scan_cells_[i].x_mm - s * scan_cells_[i].y_mm + tx;
    float fy = s * scan_cells_[i].x_mm + c * scan_cells_[i].y_mm + ty;
    fx = clamp_f(fx, -1.0f, w_max);
    fy = clamp_f(fy, -1.0f, h_max);
    // floor() for values in [-1, max]: truncation of a non-negative number.
    const std::uint32_t ix = static_cast<std::uint32_t>(static_cast<std::int32_t>(fx + 1.0f) - 1);
    const std::uint32_t iy = static_cast<std::uint32_t>(static_cast<std::int32_t>(fy + 1.0f) - 1);
    if (ix >= width || iy >= height) continue;
    const std::uint32_t idx = iy * width + ix;
    const std::uint64_t word = v.bits[idx >> 6];
    const std::uint32_t bit = idx & 63u;
    if (((word >> bit) & 1u) == 0) continue;
    const std::uint64_t below = word & ((std::uint64_t{1} << bit) - 1u);
    const std::uint32_t r = v.rank[idx >> 6] + static_cast<std::uint32_t>(__builtin_popcountll(below));
    hits += stamp_[r] != gen ? 1u : 0u;
    stamp_[r] = gen;
  }
  return hits;
}

Result<std::uint32_t> FinePoseEstimator::overlap_count(const Map& map, std::uint16_t node,
                                                       Span<const Point2> robot_scan_mm, const Pose2& pose) {
  FineSeed seed{node, pose};
  FinePoseConfig config;
  HL_TRY(validate(map, Span<const FineSeed>(&seed, 1), robot_scan_mm, config));
  prepare_scan(robot_scan_mm);
  return overlap(map.grids().view(node), static_cast<float>(pose.x_mm), static_cast<float>(pose.y_mm),
                 static_cast<float>(pose.theta_rad));
}

void FinePoseEstimator::weigh(const FinePoseConfig& config, float kernel_mm) {
  Particle* p = particles_[current_];
  if (config.variant == FineVariant::kPaper) {
    for (std::uint32_t n = 0; n < count_; ++n) {
      overlap_[n] = overlap(views_[p[n].node], p[n].x_mm, p[n].y_mm, p[n].theta_rad);
    }
    (void)paper_weights(Span<const std::uint32_t>(overlap_, count_), config.K, Span<float>(score_, count_));
  } else {
    const float inv_kernel2 = 1.0f / squared(kernel_mm);
    const std::uint32_t points = kernel_mm > kCoarseKernelMm ? (filter_count_ + 1) / 2 : filter_count_;
    for (std::uint32_t n = 0; n < count_; ++n) {
      score_[n] = field_score(views_[p[n].node], filter_scan_, points, p[n].x_mm, p[n].y_mm, p[n].theta_rad,
                              inv_kernel2);
    }
    relative_weights(score_, count_, static_cast<float>(config.default_K), score_);
    if (factors_active_) {
      float sum = 0.0f;
      for (std::uint32_t n = 0; n < count_; ++n) {
        score_[n] *= node_factor_[p[n].node];
        sum += score_[n];
      }
      const float inv = 1.0f / sum;  // every factor is positive
      for (std::uint32_t n = 0; n < count_; ++n) score_[n] *= inv;
    }
  }
  // Eq. 10: c_0 = 0, c_n = c_{n-1} + π_n.
  float c = 0.0f;
  for (std::uint32_t n = 0; n < count_; ++n) {
    p[n].weight = score_[n];
    c += score_[n];
    cumulative_[n] = c;
  }
  cumulative_[count_ - 1] = 1.0f;  // guard against rounding: every u in [0, 1) finds a sample
}

void FinePoseEstimator::update_spread() {
  // Weighted std of x, y, θ per node (kDefault annealed proposal).
  double sw[kMaxNodes] = {}, sx[kMaxNodes] = {}, sy[kMaxNodes] = {}, sxx[kMaxNodes] = {}, syy[kMaxNodes] = {};
  double sc[kMaxNodes] = {}, ss[kMaxNodes] = {};
  const Particle* p = particles_[current_];
  for (std::uint32_t n = 0; n < count_; ++n) {
    const std::uint8_t k = p[n].node;
    const double w = p[n].weight;
    sw[k] += w;
    sx[k] += w * p[n].x_mm;
    sy[k] += w * p[n].y_mm;
    sxx[k] += w * p[n].x_mm * p[n].x_mm;
    syy[k] += w * p[n].y_mm * p[n].y_mm;
    sc[k] += w * std::cos(p[n].theta_rad);
    ss[k] += w * std::sin(p[n].theta_rad);
  }
  for (std::size_t k = 0; k < kMaxNodes; ++k) {
    if (!(sw[k] > 0.0)) continue;
    const double mx = sx[k] / sw[k], my = sy[k] / sw[k];
    const double vx = sxx[k] / sw[k] - mx * mx, vy = syy[k] / sw[k] - my * my;
    const double r = std::hypot(sc[k], ss[k]) / sw[k];  // mean resultant length
    const double vt = r > 1e-12 ? -2.0 * std::log(r < 1.0 ? r : 1.0) : 4.0;
    spread_[k][0] = static_cast<float>(kProposalPerStd * std::sqrt(vx > 0.0 ? vx : 0.0));
    spread_[k][1] = static_cast<float>(kProposalPerStd * std::sqrt(vy > 0.0 ? vy : 0.0));
    spread_[k][2] = static_cast<float>(kProposalPerStd * std::sqrt(vt));
  }
}

void FinePoseEstimator::select_and_propose(const FinePoseConfig& config) {
  const Particle* old = particles_[current_];
  Particle* next = particles_[current_ ^ 1u];
  const bool paper = config.variant == FineVariant::kPaper;
  const float ex = static_cast<float>(config.e_x_mm), ey = static_cast<float>(config.e_y_mm);
  const float et = static_cast<float>(config.e_theta_rad);
  // kPaper: one u ~ U[0,1) per sample (eq. 10 selection). kDefault: systematic, u = (n + u0) / n_s.
  const double u0 = paper ? 0.0 : rng_.uniform();
  for (std::uint32_t n = 0; n < count_; ++n) {
    const float u = static_cast<float>(paper ? rng_.uniform() : (n + u0) / count_);
    // Smallest j with c_j >= u.
    std::uint32_t lo = 0, hi = count_ - 1;
    while (lo < hi) {
      const std::uint32_t mid = (lo + hi) / 2;
      if (cumulative_[mid] >= u) {
        hi = mid;
      } else {
        lo = mid + 1;
      }
    }
    Particle s = old[lo];
    // Eq. 7: s += B w (kDefault: B annealed with the node's spread, never above B).
    float bx = ex, by = ey, bt = et;
    if (!paper) {
      const float* sp = spread_[s.node];
      bx = sp[0] < kProposalFloorMm ? kProposalFloorMm : (sp[0] > ex ? ex : sp[0]);
      by = sp[1] < kProposalFloorMm ? kProposalFloorMm : (sp[1] > ey ? ey : sp[1]);
      bt = sp[2] < kProposalFloorRad ? kProposalFloorRad : (sp[2] > et ? et : sp[2]);
    }
    s.x_mm += bx * static_cast<float>(rng_.normal());
    s.y_mm += by * static_cast<float>(rng_.normal());
    s.theta_rad = wrap_float(s.theta_rad + bt * static_cast<float>(rng_.normal()));
    next[n] = s;
  }
  current_ ^= 1u;
}

bool FinePoseEstimator::single_node() const {
  const Particle* p = particles_[current_];
  for (std::uint32_t n = 1; n < count_; ++n) {
    if (p[n].node != p[0].node) return false;
  }
  return true;
}

double FinePoseEstimator::mean_spread_mm() const {
  // Eq. 11: mean distance of the sample positions to their mean position.
  const Particle* p = particles_[current_];
  double mx = 0.0, my = 0.0;
  for (std::uint32_t n = 0; n < count_; ++n) {
    mx += p[n].x_mm;
    my += p[n].y_mm;
  }
  mx /= count_;
  my /= count_;
  double d = 0.0;
  for (std::uint32_t n = 0; n < count_; ++n) d += std::hypot(p[n].x_mm - mx, p[n].y_mm - my);
  return d / count_;
}

void FinePoseEstimator::relate_nodes(const Map& map, Span<const FineSeed> seeds) {
  related_ = true;
  for (const FineSeed& s : seeds) {
    if (map.relative_pose(seeds[0].node, s.node, &node_in_reference_[s.node]) != Status::kOk)
      related_ = false;
  }
}

double FinePoseEstimator::node_spread_mm() const {
  // Eq. 11's measure within each node: mean distance of the samples to the mean of their node.
  const Particle* p = particles_[current_];
  double sx[kMaxNodes] = {}, sy[kMaxNodes] = {};
  std::uint32_t n_of[kMaxNodes] = {};
  for (std::uint32_t n = 0; n < count_; ++n) {
    sx[p[n].node] += p[n].x_mm;
    sy[p[n].node] += p[n].y_mm;
    ++n_of[p[n].node];
  }
  for (std::size_t k = 0; k < kMaxNodes; ++k) {
    if (n_of[k] > 0) {
      sx[k] /= n_of[k];
      sy[k] /= n_of[k];
    }
  }
  double d = 0.0;
  for (std::uint32_t n = 0; n < count_; ++n)
    d += std::hypot(p[n].x_mm - sx[p[n].node], p[n].y_mm - sy[p[n].node]);
  return d / count_;
}

double FinePoseEstimator::place_spread_mm() const {
  // Eq. 11's spread with every sample put in the first seed's node frame: one place, whichever
  // node's layout each sample is weighed against.
  const Particle* p = particles_[current_];
  double mx = 0.0, my = 0.0;
  for (std::uint32_t n = 0; n < count_; ++n) {
    const Pose2& f = node_in_reference_[p[n].node];
    const double c = std::cos(f.theta_rad), s = std::sin(f.theta_rad);
    mx += f.x_mm + c * p[n].x_mm - s * p[n].y_mm;
    my += f.y_mm + s * p[n].x_mm + c * p[n].y_mm;
  }
  mx /= count_;
  my /= count_;
  double d = 0.0;
  for (std::uint32_t n = 0; n < count_; ++n) {
    const Pose2& f = node_in_reference_[p[n].node];
    const double c = std::cos(f.theta_rad), s = std::sin(f.theta_rad);
    d += std::hypot(f.x_mm + c * p[n].x_mm - s * p[n].y_mm - mx, f.y_mm + s * p[n].x_mm + c * p[n].y_mm - my);
  }
  return d / count_;
}

void FinePoseEstimator::record(Span<ParticleSnapshot> snapshots, std::uint16_t iteration,
                               std::uint16_t* written) const {
  if (snapshots.empty()) return;
  const std::size_t slot = iteration < snapshots.size() - 1 ? iteration : snapshots.size() - 1;
  ParticleSnapshot& snap = snapshots[slot];
  snap.iteration = iteration;
  snap.count = static_cast<std::uint16_t>(count_);
  std::memcpy(snap.particles, particles_[current_], count_ * sizeof(Particle));
  if (slot + 1 > *written) *written = static_cast<std::uint16_t>(slot + 1);
}

std::uint16_t FinePoseEstimator::heaviest_node(float* share) const {
  float mass[kMaxNodes] = {};
  const Particle* p = particles_[current_];
  for (std::uint32_t n = 0; n < count_; ++n) mass[p[n].node] += p[n].weight;
  std::uint16_t best = p[0].node;
  for (std::uint16_t k = 0; k < kMaxNodes; ++k) best = mass[k] > mass[best] ? k : best;
  float total = 0.0f;
  for (float m : mass) total += m;
  *share = total > 0.0f ? mass[best] / total : 0.0f;
  return best;
}

Pose2 FinePoseEstimator::weighted_mean(std::uint16_t node, bool around_heaviest) const {
  // Eq. 12 over the samples of `node` (weights renormalized), circular mean for θ; with
  // `around_heaviest`, only the samples within kModeRadius of the node's heaviest sample.
  const Particle* p = particles_[current_];
  std::uint32_t heaviest = count_;
  for (std::uint32_t n = 0; n < count_; ++n) {
    if (p[n].node == node && (heaviest == count_ || p[n].weight > p[heaviest].weight)) heaviest = n;
  }
  double sw = 0.0, sx = 0.0, sy = 0.0, sc = 0.0, ss = 0.0;
  for (int pass = 0; pass < 2 && !(sw > 0.0); ++pass) {
    for (std::uint32_t n = 0; n < count_; ++n) {
      if (p[n].node != node) continue;
      if (around_heaviest && heaviest < count_ &&
          (std::hypot(p[n].x_mm - p[heaviest].x_mm, p[n].y_mm - p[heaviest].y_mm) > kModeRadiusMm ||
           std::fabs(wrap_angle_rad(p[n].theta_rad - p[heaviest].theta_rad)) > kModeRadiusRad)) {
        continue;
      }
      // Second pass (all weights zero, which eq. 8 never gives): plain mean.
      const double w = pass == 0 ? (p[n].weight > 0.0f ? p[n].weight : 0.0) : 1.0;
      sw += w;
      sx += w * p[n].x_mm;
      sy += w * p[n].y_mm;
      sc += w * std::cos(p[n].theta_rad);
      ss += w * std::sin(p[n].theta_rad);
    }
  }
  return Pose2{sx / sw, sy / sw, std::atan2(ss, sc)};
}

Pose2 FinePoseEstimator::refine(const NodeGridView& v, const Pose2& start, float start_inlier_mm) const {
  // Iteratively reweighted Gauss-Newton, truncated least squares with a shrinking inlier radius:
  // point-to-line residuals n·(R p + t - m) where the nearest layout point has a normal,
  // point-to-point residuals elsewhere.
  const float fw_max = static_cast<float>(v.width) - 1.0f;
  const float fh_max = static_cast<float>(v.height) - 1.0f;
  Pose2 pose = start;
  float inlier_mm = start_inlier_mm > kRefineInlierMinMm ? start_inlier_mm : kRefineInlierMinMm;
  for (std::size_t it = 0; it < kMaxRefineIterations; ++it) {
    const float c = static_cast<float>(std::cos(pose.theta_rad)),
                s = static_cast<float>(std::sin(pose.theta_rad));
    const float x = static_cast<float>(pose.x_mm), y = static_cast<float>(pose.y_mm);
    const float r2max = inlier_mm * inlier_mm;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    std::uint32_t used = 0;
    for (std::uint32_t i = 0; i < scan_count_; ++i) {
      const float px = scan_[i].x_mm, py = scan_[i].y_mm;
      const float qx = c * px - s * py + x, qy = s * px + c * py + y;
      const GridPoint* m = nullptr;
      const float d2 = field_distance2(v, qx, qy, fw_max, fh_max, &m);
      if (d2 >= r2max) continue;
      ++used;
      const double ax = -s * px - c * py, ay = c * px - s * py;  // d(R p)/dθ
      const double dx = qx - m->x_mm, dy = qy - m->y_mm;
      const double dn = m->nx * dx + m->ny * dy;
      if (m->slack2_mm2 > 0.0f && dn * dn >= dx * dx + dy * dy - m->slack2_mm2) {
        const Eigen::Vector3d J(m->nx, m->ny, m->nx * ax + m->ny * ay);
        H += J * J.transpose();
        g += J * dn;
      } else {
        const Eigen::Vector3d Jx(1.0, 0.0, ax), Jy(0.0, 1.0, ay);
        H += Jx * Jx.transpose() + Jy * Jy.transpose();
        g += Jx * dx + Jy * dy;
      }
    }
    if (used < 3) break;
    // Levenberg damping keeps unobservable directions (a corridor) at the filter estimate.
    for (int k = 0; k < 3; ++k) H(k, k) += 1e-3 * H(k, k) + 1e-6;
    Eigen::Vector3d delta = -H.ldlt().solve(g);
    if (!delta.allFinite()) break;
    const double step_mm = std::hypot(delta(0), delta(1));
    if (step_mm > kRefineMaxStepMm) delta *= kRefineMaxStepMm / step_mm;
    if (std::fabs(delta(2)) > kRefineMaxStepRad) delta *= kRefineMaxStepRad / std::fabs(delta(2));
    pose.x_mm += delta(0);
    pose.y_mm += delta(1);
    pose.theta_rad = wrap_angle_rad(pose.theta_rad + delta(2));
    const bool at_min = inlier_mm <= kRefineInlierMinMm;
    if (at_min && std::hypot(delta(0), delta(1)) < kRefineStopMm && std::fabs(delta(2)) < kRefineStopRad)
      break;
    inlier_mm = inlier_mm * kRefineInlierDecay;
    if (inlier_mm < kRefineInlierMinMm) inlier_mm = kRefineInlierMinMm;
  }
  return pose;
}

Status FinePoseEstimator::load_factors(Span<const float> node_factors) {
  factors_active_ = false;
  if (node_factors.size() > kMaxNodes) return Status::kInvalidArgument;
  for (float f : node_factors) {
    if (!(f > 0.0f) || !std::isfinite(f)) return Status::kInvalidArgument;
  }
  for (std::size_t k = 0; k < kMaxNodes; ++k)
    node_factor_[k] = k < node_factors.size() ? node_factors[k] : 1.0f;
  factors_active_ = !node_factors.empty();
  return Status::kOk;
}

Pose2 FinePoseEstimator::refined_if_better(const NodeGridView& v, const Pose2& filter_pose,
                                           float kernel_mm) const {
  const Pose2 refined = refine(v, filter_pose, kernel_mm);
  // Keep the refinement only when it explains at least as many points.
  if (inlier_fraction(v, scan_, scan_count_, refined, kRefineInlierMinMm) >=
      inlier_fraction(v, scan_, scan_count_, filter_pose, kRefineInlierMinMm)) {
    return refined;
  }
  return filter_pose;
}

Status FinePoseEstimator::estimate(const Map& map, Span<const FineSeed> seeds,
                                   Span<const Point2> robot_scan_mm, const FinePoseConfig& config,
                                   Span<ParticleSnapshot> snapshots, FinePoseResult* out,
                                   Span<const float> node_factors) {
  factors_active_ = false;
  if (out == nullptr) return Status::kInvalidArgument;
  HL_TRY(load_factors(node_factors));
  HL_TRY(validate(map, seeds, robot_scan_mm, config));
  *out = FinePoseResult();
  for (const FineSeed& s : seeds) views_[s.node] = map.grids().view(s.node);
  rng_.reseed(config.seed);
  prepare_scan(robot_scan_mm);
  if (scan_count_ == 0) return Status::kEmptyInput;
  initialize(seeds, config);
  return run(map, seeds, config, snapshots, out);
}

Status FinePoseEstimator::estimate_from(const Map& map, Span<const Particle> initial,
                                        Span<const Point2> robot_scan_mm, const FinePoseConfig& config,
                                        Span<ParticleSnapshot> snapshots, FinePoseResult* out,
                                        Span<const float> node_factors) {
  factors_active_ = false;
  if (out == nullptr) return Status::kInvalidArgument;
  if (initial.empty()) return Status::kNoCandidates;
  if (initial.size() > kMaxParticles) return Status::kCapacityExceeded;
  HL_TRY(load_factors(node_factors));
  // One seed per node the samples are in (the first sample's node first): what validate() and the
  // node frames (relate_nodes) work on.
  StaticVector<FineSeed, kMaxFineSeeds> nodes;
  for (const Particle& p : initial) {
    if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.theta_rad))
      return Status::kNonFiniteInput;
    bool listed = false;
    for (const FineSeed& s : nodes) listed = listed || s.node == p.node;
    if (!listed && nodes.push_back(FineSeed{p.node, Pose2{p.x_mm, p.y_mm, p.theta_rad}}) != Status::kOk)
      return Status::kCapacityExceeded;
  }
  FinePoseConfig sized = config;
  sized.samples = static_cast<std::uint16_t>(initial.size());
  HL_TRY(validate(map, nodes.span(), robot_scan_mm, sized));
  for (const Particle& p : initial) {
    if (std::fabs(p.x_mm) > kMaxSeedOffsetMm || std::fabs(p.y_mm) > kMaxSeedOffsetMm)
      return Status::kOutOfRange;
  }
  *out = FinePoseResult();
  for (const FineSeed& s : nodes) views_[s.node] = map.grids().view(s.node);
  rng_.reseed(config.seed);
  prepare_scan(robot_scan_mm);
  if (scan_count_ == 0) return Status::kEmptyInput;
  count_ = static_cast<std::uint32_t>(initial.size());
  current_ = 0;
  for (std::uint32_t n = 0; n < count_; ++n) {
    particles_[current_][n] = initial[n];
    particles_[current_][n].theta_rad = wrap_float(initial[n].theta_rad);
    particles_[current_][n].weight = 1.0f / static_cast<float>(count_);
  }
  for (std::size_t node = 0; node < kMaxNodes; ++node) {
    spread_[node][0] = static_cast<float>(config.e_x_mm);
    spread_[node][1] = static_cast<float>(config.e_y_mm);
    spread_[node][2] = static_cast<float>(config.e_theta_rad);
  }
  return run(map, nodes.span(), config, snapshots, out);
}

Status FinePoseEstimator::run(const Map& map, Span<const FineSeed> seeds, const FinePoseConfig& config,
                              Span<ParticleSnapshot> snapshots, FinePoseResult* out) {
  const bool paper = config.variant == FineVariant::kPaper;
  // kDefault with one_place: the kernel follows how tight each node's cloud is, and samples of
  // several nodes at one place (in the map's frames) converge like the samples of one node.
  const bool one_place = !paper && config.one_place;
  related_ = false;
  if (one_place) relate_nodes(map, seeds);
  const double threshold_mm = paper ? config.d_threshold_mm : config.default_d_threshold_mm;
  float kernel_mm = kKernelMaxMm;
  weigh(config, kernel_mm);
  std::uint16_t written = 0;
  record(snapshots, 0, &written);
  std::uint16_t iteration = 0;
  bool done = false;
  double best_spread_mm = 1e30;
  std::uint16_t stall = 0;
  double last_spread_mm = one_place ? node_spread_mm() : mean_spread_mm();
  while (iteration < config.max_iterations && !done) {
    if (!paper) update_spread();
    select_and_propose(config);
    ++iteration;
    const double spread_mm = one_place ? node_spread_mm() : mean_spread_mm();
    last_spread_mm = spread_mm;
    if (!paper) {
      // Kernel radius follows the sample spread.
      kernel_mm = clamp_f(kKernelPerSpread * static_cast<float>(spread_mm), kKernelMinMm, kKernelMaxMm);
    }
    weigh(config, kernel_mm);
    record(snapshots, iteration, &written);
    done = single_node() ? spread_mm < threshold_mm : related_ && place_spread_mm() < threshold_mm;
    if (!paper && !done) {
      // kDefault: stop early when the spread has stopped shrinking (a corridor, two modes).
      if (spread_mm < kStallShrink * best_spread_mm) {
        best_spread_mm = spread_mm;
        stall = 0;
      } else if (++stall >= kStallIterations) {
        break;
      }
    }
  }

  float share = 0.0f;
  const std::uint16_t node = heaviest_node(&share);
  const Pose2 filter_pose = weighted_mean(node, !paper);
  const NodeGridView& v = views_[node];
  const Pose2 pose = paper ? filter_pose : refined_if_better(v, filter_pose, kernel_mm);
  if (!is_finite(pose)) return Status::kNonFiniteInput;  // never report ok with a NaN or infinite pose
  out->node = node;
  out->pose = pose;
  out->filter_pose = filter_pose;
  out->iterations = iteration;
  out->converged = done;
  out->node_weight_share = share;
  if (done) share = 1.0f;  // converged: all the weight is at the chosen place
  out->spread_mm = static_cast<float>(last_spread_mm);
  out->inlier_fraction = inlier_fraction(v, scan_, scan_count_, pose, kConfidenceInlierMm);
  out->confidence = out->inlier_fraction * share;
  out->snapshots_written = written;
  return Status::kOk;
}

}  // namespace hybridloc::algo
