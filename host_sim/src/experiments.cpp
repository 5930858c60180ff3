// The paper's three experiments (experiments.h): map building, free-pose draws, the three experiments
// with either camera, failure causes, and the report. Called by hybridloc-sim and tests.
#include "hybridloc/sim/experiments.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>

#include "hybridloc/algo/ablation.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/experiment4.h"
#include "hybridloc/sim/experiment5.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/rendered_camera.h"
#include "hybridloc/sim/renderer.h"
#include "hybridloc/sim/report.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

using algo::Pose2;

const char* camera_mode_name(CameraMode m) {
  return m == CameraMode::kRendered ? "rendered" : "features";
}

ErrorStats error_stats(const std::vector<Trial>& trials) {
  std::vector<double> ex, ey, et;
  for (const Trial& t : trials) {
    if (!t.has_pose()) continue;
    ex.push_back(std::fabs(t.error.x_mm));
    ey.push_back(std::fabs(t.error.y_mm));
    et.push_back(std::fabs(t.error.theta_deg));
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  ErrorStats s;
  s.count = static_cast<int>(ex.size());
  s.median = PoseError{percentile(ex, 0.5), percentile(ey, 0.5), percentile(et, 0.5)};
  s.mean = PoseError{mean(ex), mean(ey), mean(et)};
  s.p95 = PoseError{percentile(ex, 0.95), percentile(ey, 0.95), percentile(et, 0.95)};
  return s;
}

std::string failure_cause(const Trial& t) {
  if (t.observation_overflow) {
    return "scene beyond the localizer's observation (more than " + std::to_string(algo::kMaxSceneFeatures) +
           " features or " + std::to_string(algo::kMaxScanPoints) + " scan points)";
  }
  if (t.true_node < 0) return "outside every node region";
  if (t.status == Status::kEmptyInput) return "nothing observed (no scene feature or no scan point)";
  if (t.status != Status::kOk) return status_message(t.status);
  if (t.answer == algo::PlaceAnswer::kNotLocalized) return std::string("not localized: ") + t.reason;
  return t.estimated_node == t.true_node ? std::string() : std::string("wrong node");
}

std::string failure_counts(const std::vector<Trial>& trials) {
  std::map<std::string, int> counts;
  for (const Trial& t : trials) {
    const std::string cause = failure_cause(t);
    if (!cause.empty()) ++counts[cause];
  }
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [cause, n] : counts) sorted.push_back({-n, cause});
  std::sort(sorted.begin(), sorted.end());
  std::string out;
  for (const auto& [minus_n, cause] : sorted) {
    out += (out.empty() ? "" : ", ") + std::to_string(-minus_n) + " " + cause;
  }
  return out.empty() ? "none" : out;
}

namespace {

// Everything one run shares; big algo objects on the heap (host program).
struct Bench {
  std::unique_ptr<algo::Map> map = std::make_unique<algo::Map>();
  std::unique_ptr<algo::Localizer> localizer = std::make_unique<algo::Localizer>();
  std::unique_ptr<algo::Observation> obs = std::make_unique<algo::Observation>();
  std::vector<algo::ParticleSnapshot> snapshots;
  std::vector<std::string> ablations;  // --fine-ablate (checked by run_experiments)
  // The rendered camera (rendered: null with the feature-level camera).
  RenderedRig rig;
  RenderedCamera* rendered = nullptr;

  // One observation (scene features and scan) of `sim`'s scene at p.
  Status observe(const Simulator& sim, const Pose2& p, algo::Rng& rng,
                 std::vector<FeatureTruth>* truth = nullptr) {
    if (rendered != nullptr) return observe_rendered(sim, *rendered, p, rng, obs.get(), truth);
    return sim.observe(p, rng, obs.get(), truth);
  }
};

algo::LocalizerConfig config_for(algo::FineVariant v, std::uint64_t seed,
                                 const std::vector<std::string>& ablations) {
  algo::LocalizerConfig c;
  c.fine.variant = v;
  c.fine.seed = seed;
  // The paper variant stays as printed.
  (void)algo::set_step(&c, "region_handoff", v == algo::FineVariant::kDefault);
  (void)algo::set_step(&c, "laser_guess", v == algo::FineVariant::kDefault);
  for (const std::string& a : ablations) (void)algo::ablate(a.c_str(), &c);
  return c;
}

Trial localize_once(Bench& b, const Simulator& sim, const Pose2& truth_world, algo::FineVariant variant,
                    std::uint64_t seed, algo::LocalizationResult* result_out, bool keep_snapshots) {
  Trial t;
  t.truth_world = truth_world;
  t.true_node = sim.region_of(Vec2{truth_world.x_mm, truth_world.y_mm});
  const World& w = sim.world();
  if (t.true_node >= 0) {
    t.truth_in_node =
        algo::compose(algo::inverse(w.nodes[static_cast<std::size_t>(t.true_node)].pose), truth_world);
  }
  static algo::LocalizationResult result;
  Span<algo::ParticleSnapshot> snaps;
  if (keep_snapshots) snaps = Span<algo::ParticleSnapshot>(b.snapshots.data(), b.snapshots.size());
  const algo::LocalizerConfig cfg = config_for(variant, seed, b.ablations);
  const auto t0 = std::chrono::steady_clock::now();
  // What the firmware does: localize(), the laser alone when the camera gave nothing (or recognized nothing).
  t.status = b.localizer->localize_with_fallback(*b.map, *b.obs, cfg, snaps, &result, nullptr);
  const auto t1 = std::chrono::steady_clock::now();
  t.localize_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  t.recognized = static_cast<int>(result.recognized.size());
  for (const algo::Label& l : result.recognized) {
    if (!t.recognized_labels.empty()) t.recognized_labels += ' ';
    t.recognized_labels += l.text;
  }
  for (const auto& c : result.candidates) t.candidates += c.candidate ? 1 : 0;
  t.answer = algo::classify_answer(t.status, result, &t.reason);
  if (t.status == Status::kOk) {
    t.estimated_node = result.node;
    t.filter_node = result.filter_node;
    t.estimate_in_node = result.pose;
    t.converged = result.converged;
    t.iterations = result.iterations;
    t.confidence = result.confidence;
    t.node_share = result.node_share;
    t.inlier_fraction = result.inlier_fraction;
    t.spread_mm = result.spread_mm;
    t.look_alike_ratio = result.measured_by("look_alike");
    t.estimate_world = algo::compose(w.nodes[result.node].pose, result.pose);
    if (t.true_node >= 0) {
      const Pose2 est_world = t.estimate_world;
      const Pose2 est_in_true =
          algo::compose(algo::inverse(w.nodes[static_cast<std::size_t>(t.true_node)].pose), est_world);
      t.error.x_mm = est_in_true.x_mm - t.truth_in_node.x_mm;
      t.error.y_mm = est_in_true.y_mm - t.truth_in_node.y_mm;
      t.error.theta_deg =
          algo::rad_to_deg(algo::wrap_angle_rad(est_in_true.theta_rad - t.truth_in_node.theta_rad));
    }
  }
  if (result_out != nullptr) *result_out = result;
  return t;
}

}  // namespace

double Trial::world_error_mm() const {
  return std::hypot(estimate_world.x_mm - truth_world.x_mm, estimate_world.y_mm - truth_world.y_mm);
}

double Trial::world_error_deg() const {
  return std::fabs(algo::rad_to_deg(algo::wrap_angle_rad(estimate_world.theta_rad - truth_world.theta_rad)));
}

bool Trial::wrong_place() const {
  return answer == algo::PlaceAnswer::kLocalized &&
         (world_error_mm() > kWrongPlaceMm || world_error_deg() > kWrongPlaceDeg);
}

bool random_free_pose(const Simulator& sim, algo::Rng& rng, Pose2* out, std::string* error,
                      double clearance_mm) {
  const World& w = sim.world();
  int free_draws = 0;
  for (int attempt = 0; attempt < kFreePoseDraws; ++attempt) {
    const Vec2 p{rng.uniform(0.0, w.width_mm), rng.uniform(0.0, w.height_mm)};
    if (!sim.is_free(p, clearance_mm)) continue;
    ++free_draws;
    if (sim.region_of(p) < 0) continue;
    *out = Pose2{p.x_mm, p.y_mm, rng.uniform(-algo::kPi, algo::kPi)};
    return true;
  }
  if (error != nullptr) {
    *error = "no free place to put the robot in world '" + w.name + "': of " +
             std::to_string(kFreePoseDraws) + " uniform draws, " + std::to_string(free_draws) + " were " +
             std::to_string(static_cast<int>(clearance_mm)) +
             " mm clear of every obstacle and person and none of them inside a node region" +
             (w.nodes.empty() ? " (the world has no nodes)" : "");
  }
  return false;
}

bool run_experiments(const ExperimentOptions& opt, std::ostream& log, std::string* error) {
  World world;
  if (opt.world_path.empty()) {
    world = builtin_home();
  } else if (!load_world(opt.world_path, &world, error)) {
    return false;
  }
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) {
    *error = "cannot create output directory " + opt.out_dir + ": " + ec.message();
    return false;
  }
  const auto run_start = std::chrono::steady_clock::now();
  Simulator sim(world);
  Bench b;
  b.snapshots.resize(80);
  for (const std::string& a : opt.ablations) {
    algo::LocalizerConfig probe;
    if (!algo::ablate(a.c_str(), &probe)) {
      *error = "unknown ablation '" + a + "'";
      return false;
    }
  }
  b.ablations = opt.ablations;
  MapBuildOptions mo;
  mo.seed = opt.seed;
  mo.station_reach_mm = opt.stations ? -1.0 : 0.0;
  if (opt.camera == CameraMode::kRendered) {
    if (!make_rendered_rig(world, opt.textures_dir, opt.eigenspace_path, &b.rig, error)) return false;
    b.rendered = b.rig.camera.get();
    mo.rendered = b.rendered;
  }
  MapBuildReport map_report;
  const Status ms = build_map(sim, mo, b.map.get(), &map_report);
  if (ms != Status::kOk) {
    *error = "map building failed: " +
             (map_report.failure.empty() ? std::string(status_message(ms)) : map_report.failure);
    return false;
  }
  log << "world '" << world.name << "': " << world.nodes.size() << " nodes, " << world.objects.size()
      << " objects; map built with " << b.map->object_count() << " node objects, " << b.map->features().size()
      << " features\n";

  const algo::FineVariant primary = opt.variant;
  const algo::FineVariant other =
      primary == algo::FineVariant::kDefault ? algo::FineVariant::kPaper : algo::FineVariant::kDefault;
  ReportData rep;
  rep.options = opt;
  rep.world = world;
  rep.map_report = map_report;
  rep.map = b.map.get();
  rep.primary = primary;
  rep.other = other;

  // Experiment 1: a random location; prefer one where several nodes are candidates (Table 1 has four).
  // When nothing is recognized at any draw, the first draw is kept: a free place, and the
  // report says why it got no pose.
  algo::Rng pick(opt.seed * 7919u + 1u);
  int best_candidates = -1;
  // (Rendered observations cost about a second each: fewer tries.)
  const int exp1_tries = b.rendered != nullptr ? 20 : 60;
  for (int i = 0; i < exp1_tries && best_candidates < 4; ++i) {
    Pose2 p;
    if (!random_free_pose(sim, pick, &p, error)) return false;
    if (i == 0) {
      rep.exp1_pose = p;
      rep.exp1_obs_seed = opt.seed * 104729u;
    }
    algo::Rng r(opt.seed * 104729u + static_cast<std::uint64_t>(i));
    (void)b.observe(sim, p, r);
    algo::RecognitionResult rr;
    const algo::LocalizerConfig cfg = config_for(primary, opt.seed, b.ablations);
    if (b.localizer->recognize(*b.map, *b.obs, cfg, &rr) != Status::kOk) continue;
    const int c = static_cast<int>(rr.candidate_count());
    if (c > best_candidates) {
      best_candidates = c;
      rep.exp1_pose = p;
      rep.exp1_obs_seed = opt.seed * 104729u + static_cast<std::uint64_t>(i);
    }
  }
  {
    algo::Rng r(rep.exp1_obs_seed);
    std::vector<FeatureTruth> truth;
    (void)b.observe(sim, rep.exp1_pose, r, &truth);
    rep.exp1_scan.assign(b.obs->scan_mm.begin(), b.obs->scan_mm.end());
    const algo::LocalizerConfig cfg = config_for(primary, opt.seed, b.ablations);
    (void)b.localizer->recognize(*b.map, *b.obs, cfg, &rep.exp1_recognition);
    rep.exp1_features.assign(b.obs->features.begin(), b.obs->features.end());
    rep.exp1[0] = localize_once(b, sim, rep.exp1_pose, primary, opt.seed, &rep.exp1_result[0], true);
    rep.exp1_snapshots.assign(b.snapshots.begin(),
                              b.snapshots.begin() + rep.exp1_result[0].snapshots_written);
    rep.exp1[1] = localize_once(b, sim, rep.exp1_pose, other, opt.seed, &rep.exp1_result[1], false);
  }
  if (rep.exp1[0].has_pose()) {
    log << "experiment 1: true node " << rep.exp1[0].true_node << ", estimated " << rep.exp1[0].estimated_node
        << ", error " << rep.exp1[0].error.x_mm << " mm, " << rep.exp1[0].error.y_mm << " mm, "
        << rep.exp1[0].error.theta_deg << " deg\n";
  } else {
    log << "experiment 1: no pose at world (" << rep.exp1_pose.x_mm << " mm, " << rep.exp1_pose.y_mm
        << " mm): " << failure_cause(rep.exp1[0])
        << (best_candidates < 0 ? "; recognition failed at every drawn place" : "") << "\n";
  }

  // Experiment 2: the same location, three people around the robot, objects removed
  // until exactly one is recognized.
  {
    Simulator dyn(world);
    algo::Rng pr(opt.seed * 15485863u + 3u);
    std::vector<PersonSpec> people;
    for (int attempt = 0; attempt < 2000 && people.size() < 3; ++attempt) {
      const double bearing = pr.uniform(-algo::kPi, algo::kPi);
      const double dist = pr.uniform(700.0, 1600.0);
      PersonSpec ps;
      ps.x_mm = rep.exp1_pose.x_mm + dist * std::cos(bearing);
      ps.y_mm = rep.exp1_pose.y_mm + dist * std::sin(bearing);
      bool ok = dyn.is_free(Vec2{ps.x_mm, ps.y_mm}, ps.radius_mm + 50.0);
      for (const PersonSpec& q : people) ok = ok && std::hypot(q.x_mm - ps.x_mm, q.y_mm - ps.y_mm) > 700.0;
      if (ok) people.push_back(ps);
    }
    dyn.set_people(people);
    rep.exp2_people = people;
    // The rendered camera sees the edited scene through a renderer of its own, rebuilt after edits.
    std::unique_ptr<Renderer> dyn_renderer;
    auto dyn_render = [&] {
      if (b.rendered == nullptr) return;
      dyn_renderer = std::make_unique<Renderer>(dyn.world(), b.rig.textures);
      b.rendered->set_renderer(*dyn_renderer);
    };
    dyn_render();
    const algo::LocalizerConfig cfg = config_for(primary, opt.seed, b.ablations);
    std::uint64_t obs_seed = opt.seed * 32452843u + 5u;
    // Keep the recognized object that belongs to the true node and to the most nodes.
    int keep = -1;
    for (int round = 0; round < 64; ++round) {
      algo::Rng r(obs_seed + static_cast<std::uint64_t>(round));
      (void)b.observe(dyn, rep.exp1_pose, r);
      algo::RecognitionResult rr;
      const Status st = b.localizer->recognize(*b.map, *b.obs, cfg, &rr);
      std::vector<int> recognized;  // world object indices
      if (st == Status::kOk) {
        for (const algo::Label& l : rr.recognized_labels) {
          for (std::size_t k = 0; k < world.objects.size(); ++k) {
            // Only objects still in the scene: a twin of the kept object (same label) that was
            // removed is not what the camera recognized.
            if (world.objects[k].label == l.text && dyn.world().objects[k].present)
              recognized.push_back(static_cast<int>(k));
          }
        }
      }
      if (keep < 0 && !recognized.empty()) {
        int best_count = -1;
        for (int k : recognized) {
          int count = 0;
          bool in_true = false;
          for (std::size_t n = 0; n < map_report.nodes.size(); ++n) {
            for (const std::string& lab : map_report.nodes[n].objects) {
              if (lab == world.objects[static_cast<std::size_t>(k)].label) {
                ++count;
                in_true = in_true || static_cast<int>(n) == rep.exp1[0].true_node;
              }
            }
          }
          const int score = count + (in_true ? 100 : 0);
          if (score > best_count) {
            best_count = score;
            keep = k;
          }
        }
      }
      if (recognized.size() == 1 && recognized[0] == keep) {
        rep.exp2_obs_seed = obs_seed + static_cast<std::uint64_t>(round);
        rep.exp2_single_object = true;
        break;
      }
      bool edited = false;
      for (int k : recognized) {
        if (k != keep) {
          dyn.set_object_present(static_cast<std::size_t>(k), false);
          rep.exp2_removed.push_back(world.objects[static_cast<std::size_t>(k)].label);
          edited = true;
        }
      }
      if (edited) dyn_render();
    }
    rep.exp2_kept = keep >= 0 ? world.objects[static_cast<std::size_t>(keep)].label : "";
    algo::Rng r(rep.exp2_obs_seed);
    (void)b.observe(dyn, rep.exp1_pose, r);
    rep.exp2_scan.assign(b.obs->scan_mm.begin(), b.obs->scan_mm.end());
    rep.exp2[0] = localize_once(b, dyn, rep.exp1_pose, primary, opt.seed, &rep.exp2_result[0], false);
    rep.exp2[1] = localize_once(b, dyn, rep.exp1_pose, other, opt.seed, &rep.exp2_result[1], false);
    if (b.rendered != nullptr) b.rendered->set_renderer(*b.rig.renderer);
  }
  if (rep.exp2[0].has_pose()) {
    log << "experiment 2: kept object " << rep.exp2_kept << ", removed " << rep.exp2_removed.size()
        << ", estimated node " << rep.exp2[0].estimated_node << " (true " << rep.exp2[0].true_node << ")\n";
  } else {
    log << "experiment 2: "
        << (rep.exp2_kept.empty() ? "no object recognized, none kept" : "kept object " + rep.exp2_kept)
        << "; no pose: " << failure_cause(rep.exp2[0]) << "\n";
  }

  // Experiment 3: N random free positions, the same observations for both variants. Each scene has
  // 0-4 people around the robot and 0-30 % of the objects removed, drawn from the seed (the map was
  // built without them).
  algo::Rng pos_rng(opt.seed * 49979687u + 11u);
  Simulator scene(world);
  // Experiment 4 at the same positions and scenes (experiment4.h): look again while ambiguous.
  Experiment4 exp4(sim, *b.map, *b.localizer, *b.obs,
                   [&b](const Simulator& s, const Pose2& at, algo::Rng& r) { return b.observe(s, at, r); });
  std::unique_ptr<Renderer> scene_renderer;
  for (int i = 0; i < opt.positions; ++i) {
    Pose2 p;
    if (!random_free_pose(sim, pos_rng, &p, error)) return false;
    algo::Rng sr(opt.seed * 67867967u + static_cast<std::uint64_t>(i));
    std::vector<PersonSpec> people;
    const int want = opt.scene_changes ? static_cast<int>(sr.uniform(0.0, 5.0)) : 0;  // 0..4
    for (int attempt = 0; attempt < 200 && static_cast<int>(people.size()) < want; ++attempt) {
      const double bearing = sr.uniform(-algo::kPi, algo::kPi);
      const double dist = sr.uniform(700.0, 3000.0);
      PersonSpec ps;
      ps.x_mm = p.x_mm + dist * std::cos(bearing);
      ps.y_mm = p.y_mm + dist * std::sin(bearing);
      bool ok = sim.is_free(Vec2{ps.x_mm, ps.y_mm}, ps.radius_mm + 50.0);
      for (const PersonSpec& q : people) ok = ok && std::hypot(q.x_mm - ps.x_mm, q.y_mm - ps.y_mm) > 700.0;
      if (ok) people.push_back(ps);
    }
    const double removed_share = opt.scene_changes ? sr.uniform(0.0, 0.3) : 0.0;
    int removed = 0;
    std::string removed_labels;
    for (std::size_t k = 0; k < world.objects.size(); ++k) {
      const bool present = world.objects[k].present && !(sr.uniform(0.0, 1.0) < removed_share);
      scene.set_object_present(k, present);
      if (world.objects[k].present && !present) {
        ++removed;
        if (!removed_labels.empty()) removed_labels += ' ';
        removed_labels += world.objects[k].label;
      }
    }
    scene.set_people(people);
    rep.exp3_people += static_cast<int>(people.size());
    rep.exp3_removed += removed;
    if (b.rendered != nullptr) {
      scene_renderer = std::make_unique<Renderer>(scene.world(), b.rig.textures);
      b.rendered->set_renderer(*scene_renderer);
    }
    algo::Rng r(opt.seed * 86028121u + static_cast<std::uint64_t>(i));
    const Status observed = b.observe(scene, p, r);
    for (int v = 0; v < 2; ++v) {
      Trial t = localize_once(b, sim, p, v == 0 ? primary : other, opt.seed + static_cast<std::uint64_t>(i),
                              nullptr, false);
      t.people = static_cast<int>(people.size());
      t.removed_labels = removed_labels;
      if (observed != Status::kOk) {  // part of the scene was cut off: no honest pose from it
        t.status = observed;
        t.observation_overflow = true;
      }
      rep.exp3[v].push_back(t);
    }
    if (observed == Status::kOk) {
      const std::uint64_t trial_seed = opt.seed + static_cast<std::uint64_t>(i);
      rep.exp4.push_back(exp4.trial(scene, p, config_for(primary, trial_seed, b.ablations), trial_seed));
    }
    if (b.rendered != nullptr && (i + 1) % 25 == 0)
      log << "experiment 3: " << i + 1 << " positions\n" << std::flush;
  }
  if (b.rendered != nullptr) b.rendered->set_renderer(*b.rig.renderer);
  // Experiment 5: tracking after the answer, kidnappings (experiment5.h).
  {
    Experiment5Options o5;
    o5.seed = opt.seed;
    rep.exp5 = run_experiment5(
        sim, *b.map, *b.localizer, *b.obs, config_for(primary, opt.seed, b.ablations),
        [&](const Pose2& p, algo::Rng& r, algo::Observation*) { return b.observe(sim, p, r); }, o5);
    log << experiment5_summary(rep.exp5) << "\n";
  }
  if (b.rendered != nullptr) {
    const RenderedCameraTiming& t = b.rendered->timing();
    const double dirs = std::max(1, t.images / 2);
    std::ostringstream note;
    note << world.camera.image_width_px << " x " << world.camera.image_height_px << " px stereo pairs, "
         << t.images << " images rendered; CPU per image: render " << std::fixed << std::setprecision(1)
         << t.render_ms / std::max(1, t.images) << " ms; per direction: SIFT and stereo "
         << t.features_ms / dirs << " ms; " << t.features / dirs << " features a direction";
    rep.camera_note = note.str();
    log << "rendered camera: " << rep.camera_note << "\n";
  }
  log << experiment4_line(summarize_experiment4(rep.exp4)) << "\n";
  rep.run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
  if (!write_report(rep, error)) return false;
  log << "wrote " << opt.out_dir << "/report.md, results.json and figures\n";
  log << summary_line(rep) << "\n";
  if (error_stats(rep.exp3[0]).count == 0) {
    *error = "nothing measured: no position of experiment 3 got a pose (" + failure_counts(rep.exp3[0]) +
             "); see " + opt.out_dir + "/report.md";
    return false;
  }
  return true;
}

}  // namespace hybridloc::sim
