// The second look (docs/firmware.md, "localize with continue"): after an answer that is `ambiguous`
// (or did not converge), LookAgain keeps what the localizer learned — the final samples and the
// places it could not tell apart (the answer's place, the other place a veto named, every candidate's
// coarse pose) — and suggests a motion that would tell the two leading places apart. When the robot
// has moved, look() moves the kept samples and places by the odometry (with its noise), lets the new
// view's recognition add seeds of its own, weighs everything by the new scan (Localizer::look_again)
// and answers, saying which of the earlier places the new view ruled out. Up to kMaxLooks times in a
// row; a localized or not_localized answer, or the limit, drops the state.
//
// All storage is inside the object (34,016 B on x86_64): keep it in static storage. No heap, no stdio.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/rng.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

inline constexpr std::uint8_t kMaxLooks = 2;                      // continues after one fresh answer
inline constexpr std::size_t kMaxLookHypotheses = kMaxFineSeeds;  // places kept from one answer
inline constexpr std::size_t kMaxLookSamples = 512;               // samples of a look, and kept
inline constexpr std::size_t kLookSamplesPerPlace = 8;            // most samples drawn around a kept place
// The second look's initial samples: this share drawn from the earlier samples (moved), this share
// around the kept places (moved), the rest from the new view's seeds (or the earlier samples, when the
// new view recognized nothing).
inline constexpr float kLookSampleShare = 0.5f;
inline constexpr float kLookPlaceShare = 0.25f;
// The odometry's noise the moved samples get (one draw per sample): σ_xy = kLookOdomMm + d *
// kLookOdomPerMm, σ_θ = kLookOdomRad + d * kLookOdomRadPerMm + |Δθ| * kLookOdomRadPerRad, about twice
// the simulator's drift (sim::MapperWalkOptions).
inline constexpr double kLookOdomMm = 20.0;
inline constexpr double kLookOdomPerMm = 0.04;
inline constexpr double kLookOdomRad = 1.0 * kPi / 180.0;
inline constexpr double kLookOdomRadPerMm = 2.0 * kPi / 180.0 / 1000.0;
inline constexpr double kLookOdomRadPerRad = 0.05;
// An earlier place is ruled out when the new answer's final samples give it less than this share of
// their weight (within kSamePlaceMm / kSamePlaceDeg of its moved pose) and it is neither the answer's
// place nor the other place the new answer names.
inline constexpr float kRuledOutShare = 0.02f;
// The most a look may move (beyond it the odometry is not trusted: the state is dropped).
inline constexpr double kLookMaxMotionMm = 10000.0;

// The suggested motion: within free_mm along a straight path (free in the scan now and in the map
// around both places — every layout connected to the place's node — kLookClearanceMm to each side),
// the motion whose expected scans (rays cast in those maps' grid images) differ most.
inline constexpr std::size_t kLookHeadings = 16;  // directions tried (every 22.5°)
inline constexpr std::size_t kLookDistances = 4;  // these shares of free_mm
inline constexpr double kLookDistanceShares[kLookDistances] = {1.0 / 6.0, 1.0 / 3.0, 2.0 / 3.0, 1.0};
inline constexpr std::size_t kLookRays = 72;          // expected-scan rays (every 5°)
inline constexpr float kLookRayMaxMm = 8000.0f;       // a ray that hits nothing ends here
inline constexpr float kLookRangeDiffMm = 300.0f;     // two expected ranges differ beyond this
inline constexpr float kLookClearanceMm = 250.0f;     // the robot's radius: the path keeps this far
inline constexpr float kLookPathStepMm = 100.0f;      // the path is checked every this
inline constexpr double kLookDefaultFreeMm = 1500.0;  // free distance when the caller gives none
inline constexpr double kLookMinFreeMm = 300.0;

// One place kept from an answer, and after the next look what became of it.
struct LookPlace {
  std::uint16_t node = 0;
  Pose2 pose;              // {R} in node's frame (after look(): moved by the motion)
  bool ruled_out = false;  // after look()
  float share = 0.0f;      // after look(): weight of the new final samples at the place
};

enum class MotionVerdict : std::uint8_t {
  kSuggested,     // a motion with differing expected scans
  kNoOtherPlace,  // no map node to look in (not an answer of this map)
  kNoFreePath,    // no direction is free for even the shortest distance, in the scan and both maps
  kNewView,       // free paths, but none where the expected scans differ more than here: the
                  // longest one, for a new view (of the objects, too)
};

struct SuggestedMotion {
  MotionVerdict verdict = MotionVerdict::kNoOtherPlace;
  Pose2 motion;              // in the robot's frame at the answer: drive heading_rad, distance_mm
  double heading_rad = 0.0;  // robot frame, 0 ahead, positive to the left
  double distance_mm = 0.0;
  std::uint16_t node_a = 0;  // the two places told apart (a: the answer's)
  Pose2 pose_a;
  bool has_other = false;  // false: b is a (no other place), the motion is for a new view
  std::uint16_t node_b = 0;
  Pose2 pose_b;
  std::uint16_t rays = kLookRays;
  std::uint16_t differing_rays = 0;      // after the motion
  std::uint16_t differing_rays_now = 0;  // at the answer's pose
  std::uint16_t free_paths = 0;          // motions tried that were free in the scan and both maps
  std::uint16_t blocked_by_scan = 0;     // motions tried that the scan now blocks
  std::uint16_t blocked_by_map = 0;      // ... that the scan lets through but a place's map blocks
};

const char* motion_verdict_name(MotionVerdict v);  // "suggested", "no_other_place", ...

// What look() answers about the earlier state, beside the LocalizationResult.
struct LookReport {
  std::uint8_t look = 0;  // 1 for the first continue
  Pose2 motion;           // as used
  StaticVector<LookPlace, kMaxLookHypotheses> earlier;
  std::uint16_t ruled_out = 0;
};

class LookAgain {
 public:
  // After an answer (`answer` as classify_answer() gave it; `samples`: its final samples, may be
  // null): keeps the state when it is ambiguous, or localized without converging, and looks are left;
  // otherwise drops it. `continued`: the answer came from look() (the count goes on), else a fresh
  // answer (the count starts again). True when a state is kept.
  bool keep(const Map& map, const LocalizationResult& result, PlaceAnswer answer,
            const ParticleSnapshot* samples, bool continued);
  void drop();
  bool active() const { return active_; }
  std::uint8_t looks() const { return looks_; }  // continues since the fresh answer
  std::uint8_t looks_left() const { return active_ ? static_cast<std::uint8_t>(kMaxLooks - looks_) : 0; }
  Span<const LookPlace> places() const { return places_.span(); }

  // The second look: `motion` is {R} at the new pose in {R} at the answer (the odometry's delta).
  // kNoCandidates without a kept state; kOutOfRange for a motion beyond kLookMaxMotionMm (the state
  // is dropped); otherwise what Localizer::look_again returns. *report: the earlier places, moved,
  // with what the new view made of them. The caller keep()s the new answer (continued = true).
  Status look(const Map& map, const Observation& obs, const LocalizerConfig& config, const Pose2& motion,
              Localizer& localizer, Span<ParticleSnapshot> snapshots, LocalizationResult* out,
              LookReport* report);

  // The motion that would tell the answer's place from the other one (the other place the answer
  // names, else the first kept place elsewhere). free_mm: how far the robot may go; the path must be
  // free in the robot's scan now (`scan_mm`, robot frame) and in both places' layouts.
  SuggestedMotion suggest(const Map& map, const LocalizationResult& result, Span<const Point2> scan_mm,
                          double free_mm) const;

 private:
  void add_place(const Map& map, std::uint16_t node, const Pose2& pose);
  // The place to tell the answer's from: the other place the answer names, else the heaviest kept
  // sample elsewhere, else a kept place elsewhere.
  bool other_place(const Map& map, const LocalizationResult& result, std::uint16_t* node, Pose2* pose) const;
  void move_samples(const Pose2& motion, std::uint64_t seed);
  void judge(const Map& map, const LocalizationResult& out, Span<const ParticleSnapshot> snapshots,
             LookReport* report) const;

  bool active_ = false;
  std::uint8_t looks_ = 0;
  StaticVector<LookPlace, kMaxLookHypotheses> places_;
  Particle samples_[kMaxLookSamples];
  std::uint16_t sample_count_ = 0;
  Particle
      prior_[kMaxLookSamples + kMaxLookHypotheses * kLookSamplesPerPlace];  // the moved samples and places
  std::uint16_t prior_count_ = 0;
  Particle scratch_[kMaxLookSamples];  // the initial samples of the look (Localizer::look_again)
  Rng rng_;
};

}  // namespace hybridloc::algo
