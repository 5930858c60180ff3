// hybridloc-bench localize: times the three stages of one localization on a
// fixed scene of the home world, many repetitions, and prints the static memory
// of the localizer. Peers measured in the same run: the paper's fine-pose
// variant, and (when built with OpenCV) OpenCV's brute-force 2-NN matcher on
// the same descriptors as the recognition stage.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiments.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

#if defined(HYBRIDLOC_HAVE_OPENCV)
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#endif

namespace hybridloc::bench {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Stats {
  double median = 0, p95 = 0;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  return Stats{at(0.5), at(0.95)};
}

void row(const char* name, const std::vector<double>& v) {
  const Stats s = stats(v);
  std::printf("| %-44s | %8.3f | %8.3f |\n", name, s.median, s.p95);
}

}  // namespace

int run_localize(int argc, char** argv) {
  int reps = 200;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repetitions") == 0 && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: hybridloc-bench localize [--repetitions N] [--seed N]\n");
      return 2;
    }
  }
  const sim::World world = sim::builtin_home();
  sim::Simulator simulator(world);
  auto map = std::make_unique<algo::Map>();
  auto localizer = std::make_unique<algo::Localizer>();
  auto obs = std::make_unique<algo::Observation>();
  auto rr = std::make_unique<algo::RecognitionResult>();
  auto result = std::make_unique<algo::LocalizationResult>();
  auto seeds = std::make_unique<StaticVector<algo::FineSeed, algo::kMaxFineSeeds>>();
  sim::MapBuildOptions mo;
  mo.seed = seed;
  if (sim::build_map(simulator, mo, map.get()) != Status::kOk) {
    std::fprintf(stderr, "hybridloc-bench: map building failed\n");
    return 1;
  }
  // The fixed scene: the first free position of the seed that sees at least three objects.
  algo::Rng rng(seed * 7919u + 1u);
  algo::Pose2 pose;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    std::string error;
    if (!sim::random_free_pose(simulator, rng, &pose, &error)) {
      std::fprintf(stderr, "hybridloc-bench: %s\n", error.c_str());
      return 1;
    }
    algo::Rng r(seed);
    (void)simulator.observe(pose, r, obs.get());
    algo::LocalizerConfig cfg;
    if (localizer->recognize(*map, *obs, cfg, rr.get()) == Status::kOk && rr->recognized_labels.size() >= 3)
      break;
  }
  std::printf(
      "hybridloc-bench localize: home world, seed %llu, scene at (%.0f, %.0f) mm with %zu features, %zu scan "
      "points; map %zu nodes, %zu objects, %zu features; %d repetitions, one thread\n\n",
      static_cast<unsigned long long>(seed), pose.x_mm, pose.y_mm, obs->features.size(), obs->scan_mm.size(),
      map->node_count(), map->object_count(), map->features().size(), reps);

  std::printf("| stage [ms]                                   |   median |      p95 |\n|---|---|---|\n");
  for (algo::FineVariant v : {algo::FineVariant::kDefault, algo::FineVariant::kPaper}) {
    algo::LocalizerConfig cfg;
    cfg.fine.variant = v;
    (void)algo::set_step(&cfg, "region_handoff", v == algo::FineVariant::kDefault);
    std::vector<double> t_rec, t_coarse, t_fine, t_all;
    for (int i = 0; i < reps; ++i) {
      cfg.fine.seed = seed + static_cast<std::uint64_t>(i);
      auto t0 = Clock::now();
      const Status s1 = localizer->recognize(*map, *obs, cfg, rr.get());
      t_rec.push_back(ms_since(t0));
      t0 = Clock::now();
      const Status s2 = localizer->coarse(*map, *obs, cfg, *rr, result.get(), *seeds);
      t_coarse.push_back(ms_since(t0));
      t0 = Clock::now();
      const Status s3 =
          localizer->fine(*map, *obs, cfg, seeds->span(), Span<algo::ParticleSnapshot>(), result.get());
      t_fine.push_back(ms_since(t0));
      t0 = Clock::now();
      const Status s4 = localizer->localize(*map, *obs, cfg, Span<algo::ParticleSnapshot>(), result.get());
      t_all.push_back(ms_since(t0));
      if (s1 != Status::kOk || s2 != Status::kOk || s3 != Status::kOk || s4 != Status::kOk) {
        std::fprintf(stderr, "hybridloc-bench: localization failed: %s\n",
                     status_message(s1 != Status::kOk   ? s1
                                    : s2 != Status::kOk ? s2
                                    : s3 != Status::kOk ? s3
                                                        : s4));
        return 1;
      }
    }
    const std::string name = algo::fine_variant_name(v);
    if (v == algo::FineVariant::kDefault) {
      row("1 recognition (NN + ratio + spectral, eq. 1-2)", t_rec);
      row("2 coarse pose (SVD fit per candidate)", t_coarse);
    }
    row(("3 fine pose, " + name + " variant").c_str(), t_fine);
    row(("localize() total, " + name + " variant").c_str(), t_all);
  }
#if defined(HYBRIDLOC_HAVE_OPENCV)
  {
    // Peer: OpenCV's brute-force 2-NN over the same scene and map descriptors.
    cv::Mat scene(static_cast<int>(obs->features.size()), static_cast<int>(algo::kDescriptorDim), CV_32F);
    for (std::size_t i = 0; i < obs->features.size(); ++i)
      std::memcpy(scene.ptr<float>(static_cast<int>(i)), obs->features[i].descriptor.v,
                  sizeof(algo::Descriptor));
    const auto mf = map->features();
    cv::Mat model(static_cast<int>(mf.size()), static_cast<int>(algo::kDescriptorDim), CV_32F);
    for (std::size_t i = 0; i < mf.size(); ++i)
      std::memcpy(model.ptr<float>(static_cast<int>(i)), mf[i].descriptor.v, sizeof(algo::Descriptor));
    cv::setNumThreads(1);
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<double> t_cv;
    std::vector<std::vector<cv::DMatch>> knn;
    for (int i = 0; i < reps; ++i) {
      const auto t0 = Clock::now();
      matcher.knnMatch(scene, model, knn, 2);
      t_cv.push_back(ms_since(t0));
    }
    row("peer: OpenCV BFMatcher 2-NN, same descriptors", t_cv);
  }
#else
  std::printf("| peer: OpenCV BFMatcher 2-NN (not built: no OpenCV) |  |  |\n");
#endif
  std::printf(
      "\nstatic memory: Localizer %zu bytes, Map %zu bytes, Observation %zu bytes, LocalizationResult %zu "
      "bytes, "
      "ParticleSnapshot %zu bytes\n",
      sizeof(algo::Localizer), sizeof(algo::Map), sizeof(algo::Observation), sizeof(algo::LocalizationResult),
      sizeof(algo::ParticleSnapshot));
  return 0;
}

}  // namespace hybridloc::bench
