// ScanGraph (scan_graph.h): the fine-pose filter as a scan matcher, as in the CARMEN evaluation
// (docs/carmen.md): the reference scan is a one-node map, the other scan is placed by the filter
// from a first guess.
#include "scan_graph.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <queue>
#include <utility>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/laser_search.h"
#include "hybridloc/algo/map_model.h"
#include "pose_graph.h"

namespace hybridloc::mapping::detail {
namespace {

// A match is kept when this share of the scan lies on the reference layout ...
constexpr float kStepMinInliers = 0.5f;
constexpr float kClosureMinInliers = 0.6f;
// ... and it moved the first guess by at most this much (more: the filter slid along a wall or
// locked onto another wall).
constexpr double kStepMaxShiftMm = 300.0;
constexpr double kStepMaxShiftDeg = 10.0;
constexpr double kClosureMaxShiftMm = 500.0;
constexpr double kClosureMaxShiftDeg = 10.0;
// Node scans are matched to walk scans at most this far away by the chained poses, and not to the
// scans right beside them in the walk (already linked).
constexpr double kClosureRadiusMm = 2500.0;
constexpr std::size_t kClosureMinGap = 2;
// Walk scans (not node scans) are matched to at most this many earlier walk scans, the nearest by the
// chained poses within this distance.
constexpr std::size_t kWalkClosuresPerScan = 6;
constexpr double kWalkClosureRadiusMm = kClosureRadiusMm;
constexpr std::size_t kWalkClosureMinGap = 2;  // b - a: the scan two before is the nearest
// ... kept at this share of inliers (node closures: kClosureMinInliers). Measured on 9 generated worlds
// and the home: walk closures at 60-70 % inliers are off by more than 0.5° in 60 of 819, at 70-80 % in
// 29 of 1056, above 80 % in 1 of 4040; at 0.6 apartment 1's nodes turned 0.5° (68 mm), at 0.8 the
// apartments lost closures they needed (node poses 17 mm off on average, 11.5 at 0.7).
constexpr float kWalkClosureMinInliers = 0.7f;
// A step whose match from the odometry guess is refused is tried again from guesses turned by these
// (degrees): turning on the spot is where odometry errs most (2 % of a U-turn is 3.6°, one σ), and a
// heading 12° off is beyond what the match itself corrects. The best kept match wins.
constexpr double kStepRetryTurnsDeg[] = {8.0, -8.0, 16.0, -16.0, 24.0, -24.0};
// Link costs for the shortest chain: a refused match (odometry) counts as many matched links.
constexpr double kMatchedCost = 1.0;
constexpr double kOdometryCost = 8.0;
// The pose graph's uncertainty of a link: a match, σ divided by its inlier fraction; measured: on 7
// generated worlds (seeds 2, 3, 5 and the home) matches are 4–6 mm (median) and 0.03–0.08° off the
// truth; a refused match (the odometry step, or the identity without odometry) much weaker, for the
// graph to bend there rather than at the matches.
constexpr double kMatchSigmaMm = 6.0;
constexpr double kMatchSigmaDeg = 0.05;
constexpr double kOdometrySigmaMm = 200.0;
constexpr double kOdometrySigmaDeg = 8.0;
// Without odometry (RecordedScan::has_odometry false) a step has no guess: it is matched from the step
// before it (the robot keeps going) and from the identity (it stood still); when neither gives this
// share of inliers, from the best poses of a laser grid search of the square kBlindSearchHalfMm around
// the scan before (the localizer's laser-only search on a one-node map), and the best match wins.
constexpr float kBlindAcceptInliers = 0.75f;
constexpr float kBlindSearchHalfMm = 800.0f;
constexpr std::size_t kBlindSearchSeeds = 6;
// From the search's poses and the grid, the filter may move further than from an odometry guess (the
// grid is coarse; there is no odometry to disagree with): the inliers decide.
constexpr double kBlindMaxShiftMm = 600.0;
constexpr double kBlindMaxShiftDeg = 15.0;
constexpr double kBlindSeedTurnsDeg[] = {12.0, -12.0, 24.0, -24.0};
constexpr std::size_t kBlindGridHeadings = 24;
constexpr double kBlindGridStepsMm[][2] = {
    {0.0, 0.0}, {450.0, 0.0}, {-450.0, 0.0}, {0.0, 450.0}, {0.0, -450.0}};

class Matcher {
 public:
  Matcher() : map_(std::make_unique<algo::Map>()), est_(std::make_unique<algo::FinePoseEstimator>()) {}

  bool set_reference(const std::vector<algo::Point2>& scan) {
    map_->clear();
    reference_ = &scan;
    searchable_ = false;
    if (scan.empty()) return false;
    return map_->add_node("ref", Span<const algo::Point2>(scan.data(), scan.size())) == Status::kOk &&
           map_->finalize() == Status::kOk;
  }

  // The best poses of `scan` in the reference frame by the laser grid search (no guess), best first.
  std::vector<algo::Pose2> search(const std::vector<algo::Point2>& scan) {
    std::vector<algo::Pose2> out;
    if (scan.empty() || reference_ == nullptr || reference_->empty()) return out;
    if (!searchable_) {
      if (search_map_ == nullptr) search_map_ = std::make_unique<algo::Map>();
      search_map_->clear();
      const algo::Point2 square[4] = {{-kBlindSearchHalfMm, -kBlindSearchHalfMm},
                                      {kBlindSearchHalfMm, -kBlindSearchHalfMm},
                                      {kBlindSearchHalfMm, kBlindSearchHalfMm},
                                      {-kBlindSearchHalfMm, kBlindSearchHalfMm}};
      if (search_map_->add_node("ref", Span<const algo::Point2>(reference_->data(), reference_->size())) !=
              Status::kOk ||
          search_map_->set_node_region(0, Span<const algo::Point2>(square)) != Status::kOk ||
          search_map_->finalize() != Status::kOk) {
        return out;
      }
      searchable_ = true;
    }
    if (laser_search_ == nullptr) laser_search_ = std::make_unique<algo::LaserGlobalSearch>();
    algo::LaserSearchConfig cfg;
    cfg.seeds_per_node = kBlindSearchSeeds;
    StaticVector<algo::LaserSearchSeed, kBlindSearchSeeds> seeds;
    if (laser_search_->search(*search_map_, Span<const algo::Point2>(scan.data(), scan.size()), cfg, *est_,
                              seeds) != Status::kOk) {
      return out;
    }
    for (const algo::LaserSearchSeed& s : seeds) out.push_back(s.seed.coarse);
    return out;
  }

  // b's frame in the reference frame, from a guess; false when refused.
  bool match(const std::vector<algo::Point2>& scan, const algo::Pose2& guess, std::uint64_t seed,
             double max_shift_mm, double max_shift_deg, float min_inliers, algo::Pose2* out, float* inliers) {
    if (scan.empty()) return false;
    algo::FinePoseConfig cfg;
    cfg.seed = seed;
    const algo::FineSeed seeds[1] = {algo::FineSeed{0, guess}};
    algo::FinePoseResult r;
    const Status s = est_->estimate(*map_, Span<const algo::FineSeed>(seeds),
                                    Span<const algo::Point2>(scan.data(), scan.size()), cfg,
                                    Span<algo::ParticleSnapshot>(), &r);
    if (s != Status::kOk && s != Status::kNotConverged) return false;
    *inliers = r.inlier_fraction;
    const double shift = std::hypot(r.pose.x_mm - guess.x_mm, r.pose.y_mm - guess.y_mm);
    const double turn = std::fabs(algo::wrap_angle_rad(r.pose.theta_rad - guess.theta_rad));
    if (r.inlier_fraction < min_inliers || shift > max_shift_mm || turn > algo::deg_to_rad(max_shift_deg)) {
      return false;
    }
    *out = r.pose;
    return true;
  }

 private:
  std::unique_ptr<algo::Map> map_;
  std::unique_ptr<algo::FinePoseEstimator> est_;
  const std::vector<algo::Point2>* reference_ = nullptr;
  std::unique_ptr<algo::Map> search_map_;  // the reference with a square region, for search()
  bool searchable_ = false;
  std::unique_ptr<algo::LaserGlobalSearch> laser_search_;
};

// A step without odometry (the matcher's reference is the scan before): see kBlindAcceptInliers.
// `previous`: the step before, when it was matched. Sets l->b_in_a and l->matched.
void match_without_guess(Matcher& matcher, const std::vector<algo::Point2>& scan, const algo::Pose2* previous,
                         std::uint64_t seed, ScanLink* l, ScanGraphStats* stats) {
  std::vector<algo::Pose2> guesses;
  if (previous != nullptr) guesses.push_back(*previous);
  guesses.push_back(algo::Pose2{});
  float best = 0.0f;
  auto try_from = [&](const algo::Pose2& guess, std::uint64_t s, double max_mm, double max_deg) {
    algo::Pose2 pose;
    float inliers = 0.0f;
    if (matcher.match(scan, guess, s, max_mm, max_deg, kStepMinInliers, &pose, &inliers) && inliers > best) {
      best = inliers;
      l->b_in_a = pose;
      l->inlier_fraction = inliers;
      l->matched = true;
    }
  };
  for (std::size_t i = 0; i < guesses.size() && best < kBlindAcceptInliers; ++i) {
    try_from(guesses[i], seed + 15485863 * i, kStepMaxShiftMm, kStepMaxShiftDeg);
  }
  if (best >= kBlindAcceptInliers) return;
  const std::vector<algo::Pose2> seeds = matcher.search(scan);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    try_from(seeds[i], seed + 32452843 * (i + 1), kBlindMaxShiftMm, kBlindMaxShiftDeg);
  }
  if (!seeds.empty()) ++stats->steps_searched;
  // The search's headings are a few degrees apart and the best of them may lie beside the truth (a
  // corridor scores well turned off it): the seeds turned by kBlindSeedTurnsDeg too.
  for (std::size_t t = 0; t < std::size(kBlindSeedTurnsDeg) && !l->matched; ++t) {
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const algo::Pose2 turned{
          seeds[i].x_mm, seeds[i].y_mm,
          algo::wrap_angle_rad(seeds[i].theta_rad + algo::deg_to_rad(kBlindSeedTurnsDeg[t]))};
      try_from(turned, seed + 49979687 * (i + 1) + t, kBlindMaxShiftMm, kBlindMaxShiftDeg);
    }
  }
  // Last: a coarse grid of guesses (a U-turn in a corridor can score worse in the search than the
  // corridor's other turns).
  for (std::size_t h = 0; h < kBlindGridHeadings && !l->matched; ++h) {
    for (std::size_t g = 0; g < std::size(kBlindGridStepsMm); ++g) {
      const algo::Pose2 guess{
          kBlindGridStepsMm[g][0], kBlindGridStepsMm[g][1],
          algo::wrap_angle_rad(2.0 * algo::kPi * static_cast<double>(h) / kBlindGridHeadings)};
      try_from(guess, seed + 86028121 * (h + 1) + g, kBlindMaxShiftMm, kBlindMaxShiftDeg);
    }
  }
}

// Loop closures: every node scan against the walk's scans near it; then each walk scan against the
// kWalkClosuresPerScan nearest earlier walk scans (by the chained poses; two scans back or more): links
// that skip steps along the walk, and join the way back from a station or a corridor walked again to
// the way there. The pose graph weighs them all (pose_graph.h).
std::vector<ScanLink> match_closures(Matcher& matcher, const Recording& rec,
                                     const std::vector<algo::Pose2>& chained, std::uint64_t seed,
                                     ScanGraphStats* stats) {
  const std::size_t n = rec.scans.size();
  std::vector<char> node_scan(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (reference, scan)
  for (const RecordedNode& node : rec.nodes) {
    if (node.scan >= n) continue;
    node_scan[node.scan] = 1;
    for (std::size_t b = 0; b < n; ++b) {
      if ((b > node.scan ? b - node.scan : node.scan - b) > kClosureMinGap) pairs.emplace_back(node.scan, b);
    }
  }
  auto distance = [&](std::size_t a, std::size_t b) {
    const algo::Pose2 d = algo::compose(algo::inverse(chained[a]), chained[b]);
    return std::hypot(d.x_mm, d.y_mm);
  };
  for (std::size_t b = kWalkClosureMinGap; b < n; ++b) {
    if (node_scan[b] != 0) continue;
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t a = 0; a + kWalkClosureMinGap <= b; ++a) {
      const double d = node_scan[a] != 0 ? kWalkClosureRadiusMm + 1.0 : distance(a, b);
      if (d <= kWalkClosureRadiusMm) near.emplace_back(d, a);
    }
    std::sort(near.begin(), near.end());
    for (std::size_t i = 0; i < near.size() && i < kWalkClosuresPerScan; ++i)
      pairs.emplace_back(near[i].second, b);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
    return x.first < y.first;
  });  // one reference at a time
  std::vector<ScanLink> out;
  std::size_t reference = n;
  bool usable = false;
  for (const auto& [a, b] : pairs) {
    if (a != reference) {
      reference = a;
      usable = matcher.set_reference(rec.scans[a].points_mm);
    }
    const algo::Pose2 guess = algo::compose(algo::inverse(chained[a]), chained[b]);
    if (!usable || std::hypot(guess.x_mm, guess.y_mm) > kClosureRadiusMm) continue;
    ++stats->closures_tried;
    ScanLink l;
    l.a = a;
    l.b = b;
    const float min_inliers = node_scan[a] != 0 ? kClosureMinInliers : kWalkClosureMinInliers;
    if (matcher.match(rec.scans[b].points_mm, guess, seed + 7919 * (a + 1) + b, kClosureMaxShiftMm,
                      kClosureMaxShiftDeg, min_inliers, &l.b_in_a, &l.inlier_fraction)) {
      l.matched = true;
      ++stats->closures;
      out.push_back(l);
    }
  }
  return out;
}

}  // namespace

void ScanGraph::build(const Recording& rec, std::uint64_t seed) {
  links_.clear();
  stats_ = ScanGraphStats{};
  const std::size_t n = rec.scans.size();
  adjacent_.assign(n, {});
  auto add = [&](const ScanLink& l) {
    adjacent_[l.a].push_back(links_.size());
    adjacent_[l.b].push_back(links_.size());
    links_.push_back(l);
  };
  Matcher matcher;
  // The walk: each scan against the one before.
  std::vector<algo::Pose2> chained(n);
  for (std::size_t k = 1; k < n; ++k) {
    ScanLink l;
    l.a = k - 1;
    l.b = k;
    const bool guessed = rec.scans[k - 1].has_odometry && rec.scans[k].has_odometry;
    const algo::Pose2 odo =
        guessed ? algo::compose(algo::inverse(rec.scans[k - 1].odometry), rec.scans[k].odometry)
                : algo::Pose2{};
    l.b_in_a = odo;
    const bool reference = matcher.set_reference(rec.scans[k - 1].points_mm);
    if (!guessed) {
      ++stats_.steps_blind;
      const bool previous = k > 1 && links_.back().matched;
      if (reference) {
        match_without_guess(matcher, rec.scans[k].points_mm, previous ? &links_.back().b_in_a : nullptr,
                            seed + k, &l, &stats_);
      }
    } else if (reference && matcher.match(rec.scans[k].points_mm, odo, seed + k, kStepMaxShiftMm,
                                          kStepMaxShiftDeg, kStepMinInliers, &l.b_in_a, &l.inlier_fraction)) {
      l.matched = true;
    }
    if (guessed && reference && !l.matched) {
      float best = 0.0f;  // every turn is tried: the best of them, not the first that passes
      for (std::size_t t = 0; t < std::size(kStepRetryTurnsDeg); ++t) {
        const algo::Pose2 turned{
            odo.x_mm, odo.y_mm,
            algo::wrap_angle_rad(odo.theta_rad + algo::deg_to_rad(kStepRetryTurnsDeg[t]))};
        algo::Pose2 pose;
        float inliers = 0.0f;
        if (matcher.match(rec.scans[k].points_mm, turned, seed + k + 104729 * (t + 1), kStepMaxShiftMm,
                          kStepMaxShiftDeg, kStepMinInliers, &pose, &inliers) &&
            inliers > best) {
          best = inliers;
          l.b_in_a = pose;
          l.inlier_fraction = inliers;
          l.matched = true;
        }
      }
      if (l.matched) ++stats_.steps_turned;
    }
    if (l.matched) {
      ++stats_.steps_matched;
    } else {
      ++stats_.steps_odometry;
    }
    chained[k] = algo::compose(chained[k - 1], l.b_in_a);
    add(l);
  }
  for (const ScanLink& l : match_closures(matcher, rec, chained, seed, &stats_)) add(l);
  optimize(rec.nodes.empty() ? 0 : rec.nodes[0].scan);
}

void ScanGraph::optimize(std::size_t fixed) {
  const std::size_t n = adjacent_.size();
  optimized_.assign(n, algo::Pose2{});
  if (fixed >= n) return;
  std::vector<PoseGraphLink> links;
  for (const ScanLink& l : links_) {
    PoseGraphLink g;
    g.a = l.a;
    g.b = l.b;
    g.b_in_a = l.b_in_a;
    if (l.matched) {
      const double f = std::fmax(l.inlier_fraction, 0.05);
      g.set_sigmas(kMatchSigmaMm / f, algo::deg_to_rad(kMatchSigmaDeg) / f);
    } else {
      g.set_sigmas(kOdometrySigmaMm, algo::deg_to_rad(kOdometrySigmaDeg));
    }
    g.may_drop = l.b != l.a + 1;  // the walk's steps join the graph; closures may be wrong
    links.push_back(g);
  }
  PoseGraphStats gs;
  optimized_ = optimize_pose_graph(chained_poses_from(fixed), links, fixed, PoseGraphOptions{}, &gs);
  stats_.closures_dropped = gs.dropped;
  stats_.graph_iterations = gs.iterations;
}

std::vector<algo::Pose2> ScanGraph::poses_from(std::size_t from) const {
  const std::size_t n = optimized_.size();
  std::vector<algo::Pose2> pose(n);
  if (from >= n) return pose;
  const algo::Pose2 to_from = algo::inverse(optimized_[from]);
  for (std::size_t k = 0; k < n; ++k) pose[k] = algo::compose(to_from, optimized_[k]);
  pose[from] = algo::Pose2{};
  return pose;
}

std::vector<algo::Pose2> ScanGraph::chained_poses_from(std::size_t from) const {
  const std::size_t n = adjacent_.size();
  std::vector<algo::Pose2> pose(n);
  if (from >= n) return pose;
  // Dijkstra; pose[k] is scan k's frame in `from`'s frame along the cheapest chain.
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  cost[from] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [c, k] = queue.top();
    queue.pop();
    if (c > cost[k]) continue;
    for (const std::size_t li : adjacent_[k]) {
      const ScanLink& l = links_[li];
      const bool forward = l.a == k;
      const std::size_t m = forward ? l.b : l.a;
      const double nc = c + (l.matched ? kMatchedCost : kOdometryCost);
      if (nc >= cost[m]) continue;
      cost[m] = nc;
      pose[m] = algo::compose(pose[k], forward ? l.b_in_a : algo::inverse(l.b_in_a));
      queue.push({nc, m});
    }
  }
  return pose;
}

}  // namespace hybridloc::mapping::detail
