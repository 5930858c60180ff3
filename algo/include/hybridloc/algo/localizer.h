// The three stages in one call: recognition -> coarse pose per candidate ->
// fine pose over all candidates. A Localizer holds all its scratch memory
// (about a few megabytes): keep it in static storage.
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/algo/laser_search.h"
#include "hybridloc/algo/local_search.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/recognition.h"
#include "hybridloc/algo/rigid_fit.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct LocalizerConfig {
  RecognitionConfig recognition;
  FinePoseConfig fine;
  LaserSearchConfig laser_search;   // localize_laser_only()
  float coarse_inlier_mm = 200.0f;  // trimmed refit of the coarse pose drops residuals above this
  // When the fine pose lies in the area (MapNode::region_mm) of another node, hand
  // it over to that node and refine it there (docs/decisions.md). Off: the node is
  // where the samples converged, as in the paper.
  bool region_handoff = true;
  // kDefault: a coarse pose that lies in the area of another node also seeds that node, at the same
  // place (the node poses in the map relate the frames). The robot's surroundings are in the layout of
  // the node whose area it stands in, not always in that of the node whose objects it recognized.
  // Off (--fine-ablate seed_handoff): only the recognized nodes are seeded, as in the paper.
  bool seed_handoff = true;
  // kDefault: after the fine pose converged, every seed at another place of the map (of any node,
  // the chosen one too) gets a fine pose of its own. When one ends at another place and explains at least
  // kLookAlikeMinRatio of the scan points the chosen one explains, and no recognized object favours
  // the chosen node over it (unique_object_factors), the answer names it (LocalizationResult::look_alike):
  // the laser alone chose between look-alike places. Off (--fine-ablate look_alike): not checked.
  bool look_alike_check = true;
  // kDefault: when every object recognized in the scene has a twin at another place of the map
  // (Map::has_twin), no object tells the places apart and the answer says so
  // (LocalizationResult::only_twins). Off (--fine-ablate twins): not checked.
  bool twin_check = true;
  // kDefault: when a candidate node with recognized objects unique to it has a coarse pose (from at
  // least kMinConflictMatches matched points, and at least half as many as the answer's node) farther
  // than kConflictMm / kConflictDeg from the answer,
  // the objects put the robot elsewhere than the laser does, and the answer says so
  // (LocalizationResult::objects_elsewhere). Off (--fine-ablate conflict): not checked.
  bool conflict_check = true;
  // kDefault: every recognized object without a twin (Map::has_twin), with at least
  // kMinObjectPoseMatches matched points, must be seen where the answer puts it: the centroid of its
  // matched map points, put in the robot frame by the answer (through the arcs, whatever node holds
  // the object), within kObjectMisplacedMm of the centroid of the points the camera saw, on the floor
  // plane. Farther, the laser fitted the scan at another place than the object is seen from (a room
  // whose layout repeats beyond a table, a corridor turned around), and the answer says so
  // (LocalizationResult::object_disagrees). Off (--fine-ablate object_pose): not checked.
  bool object_pose_check = true;
  // kDefault: after the fine pose (converged or not), every candidate node with recognized objects unique
  // to it that the answer's place lacks (unique_object_factors), a coarse pose from at least
  // kMinConflictMatches matched points (and half as many as the answer's) and at another place, gets a
  // fine pose of its own from that coarse pose. When it converges and explains at least
  // kLookAlikeMinRatio of what the answer explains, it becomes the answer: the laser weighs every
  // iteration of the filter, so a layout a few per cent better at a look-alike place outweighs any
  // fixed object factor, and the objects decide only here (LocalizationResult::chosen_by_objects).
  // Off (--fine-ablate object_choice): the filter's place stands.
  bool object_choice = true;
  // kDefault: objects decide between look-alike layouts. Every candidate node's samples get, at every
  // iteration of the fine pose, a factor exp(object_evidence * u) on their weight, u being the number
  // of the recognized labels the node holds, less the fewest any seeded node holds (object_factors: a
  // twin, the same label in two places, raises both alike). 0 (--fine-ablate object_evidence) turns it
  // off.
  float object_evidence = 0.7f;
  // kDefault: when the converged answer's layout explains less than kLocalSearchBelowInliers of the
  // scan, the window around it is searched for a distinct pose that explains more (local_search.h),
  // and the fine pose from there replaces the answer when it explains kLocalSearchMinGain more. Off
  // (--fine-ablate local_search): the filter's pose stands.
  bool local_search = true;
  // kDefault: the answer's position must lie in what some layout saw: in front of the first surface
  // its node's scan (or an arc neighbour's) met near that bearing. Where no layout has looked (behind a
  // sofa, seen from the node point), a layout fits the robot's scan one furniture depth away as well as
  // at the truth, and the answer says so (LocalizationResult::unseen). Off (--fine-ablate unseen).
  bool unseen_check = true;
  // localize_with_fallback(): when no object is recognized, the laser's best guess over all nodes,
  // as an ambiguous answer (LocalizationResult::nothing_recognized). Off (--fine-ablate laser_guess):
  // not localized, no place named.
  bool laser_guess = true;
};

// conflict_check: a coarse pose from fewer matched points is too weak to contradict the answer;
// coarse poses are rough, so only one this far from the answer contradicts it.
inline constexpr std::uint16_t kMinConflictMatches = 20;
inline constexpr double kConflictMm = 1500.0;
inline constexpr double kConflictDeg = 45.0;
// object_pose_check: an object counts with this many matched points (fewer: a false recognition of 9 to
// 15 points in the rendered home was seen 6.4 m off), and is misplaced this far off.
inline constexpr std::uint16_t kMinObjectPoseMatches = 20;
inline constexpr double kObjectMisplacedMm = 1000.0;

// region_handoff: the holder's own fine pose may refine the handed-over pose by this much; farther,
// its layout pulls the pose to another place and the converged pose is carried over instead.
inline constexpr double kHandoverMaxShiftMm = 200.0;
inline constexpr double kHandoverMaxShiftDeg = 5.0;

// look_alike_check: the other place's inlier fraction over the chosen one's, at least this.
inline constexpr float kLookAlikeMinRatio = 0.9f;

// The filter's per-node factors (object_evidence), kMaxNodes entries: exp(evidence * u), u the number of
// recognized labels the seeded node holds less the fewest any seeded node holds (a seed node that is
// not in `rec` holds none); 1 for nodes that are not seeded.
void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors);
// The checks' per-node factors (conflict_check, look_alike_check, object_choice): exp(evidence * u), u the
// number of the seeded node's recognized objects that have no twin (Map::has_twin): one object at one
// place, whichever nodes saw it (an office's poster seen from the corridor through its door counts for
// both); 1 for nodes without such objects.
void unique_object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds,
                           float evidence, float* factors);

struct CandidateReport {
  std::uint16_t node = 0;
  StaticVector<std::uint16_t, kMaxObjectsPerNode> common_objects;  // map object indices
  bool has_vicinity = false;
  float vicinity_probability = 0.0f;
  bool candidate = false;              // kept after the vicinity threshold
  Status coarse_status = Status::kOk;  // kOk when a coarse pose was fitted
  Pose6 coarse;                        // {R} in {N}, 6-DOF
  std::uint16_t matched_points = 0;
};

struct LocalizationResult {
  Status status = Status::kOk;
  std::uint16_t node = 0;
  Pose2 pose;                                           // {R} in the chosen node's frame
  StaticVector<CandidateReport, kMaxNodes> candidates;  // every node with a common object
  StaticVector<Label, kMaxObjects> recognized;
  std::uint16_t iterations = 0;
  bool converged = false;
  float confidence = 0.0f;
  float node_share = 0.0f;  // weight the chosen node held at the last iteration
  // Scan points within 50 mm of the chosen node's layout at the pose; after a hand-over, the better
  // of the two nodes' layouts at that place (the node the samples converged in, and the holder).
  float inlier_fraction = 0.0f;
  float spread_mm = 0.0f;  // the samples' spread (eq. 11) at the last iteration
  std::uint16_t snapshots_written = 0;
  bool handed_over = false;    // the pose was handed over from the filter's node
  bool moved_locally = false;  // local_search replaced the filter's pose by a better one nearby
  // object_choice: objects unique to another candidate node put the robot at a place whose layout fits
  // the scan as well as the filter's answer; the answer is that place. objects_overruled_node: the
  // filter's answer node (after its hand-over); filter_node, snapshots and covariance are then the
  // chosen fine pose's (its seed's node, before its own hand-over).
  bool chosen_by_objects = false;
  std::uint16_t objects_overruled_node = 0;
  bool unseen = false;            // unseen_check: no layout saw the answer's position
  std::uint16_t filter_node = 0;  // the node the samples converged into (object_choice: see above)
  // localize_laser_only(): the best overlap of a seed at another place (of any node) over the best at
  // the answer's place (0..1; near 1: the layouts of two places fit the scan alike). 0 after localize().
  bool laser_only = false;
  float runner_up_ratio = 0.0f;
  // localize_laser_only(): the best fit of a layout found, as the fraction of the scan it explains: the
  // answer's inlier_fraction when the samples converged; otherwise the better of that and a fine pose
  // of its own from the grid search's best seed (the samples' mean may lie between two places).
  float best_fit_inliers = 0.0f;
  // localize_with_fallback(): features were seen but no object was recognized; the place is the
  // laser's best guess over all nodes, never more than ambiguous (place_answer.h).
  bool nothing_recognized = false;
  // localize() (and localize_laser_only()) with look_alike_check: another place whose layout fits the scan as
  // well (its inlier fraction over the chosen node's: look_alike_ratio), and no recognized object tells them
  // apart.
  bool look_alike = false;
  std::uint16_t look_alike_node = 0;
  Pose2 look_alike_pose;          // {R} in look_alike_node's frame
  float look_alike_ratio = 0.0f;  // the best ratio over the other places checked (0: none checked)
  // localize() with twin_check: every recognized object has a twin elsewhere in the map.
  bool only_twins = false;
  // localize() with conflict_check: objects unique to this node put the robot elsewhere.
  bool objects_elsewhere = false;
  std::uint16_t objects_elsewhere_node = 0;
  // localize() with object_pose_check: a recognized object without a twin is seen farther than
  // kObjectMisplacedMm from where the answer puts it (disagreeing_object: its index in the map).
  bool object_disagrees = false;
  std::uint16_t disagreeing_object = 0;
};

class Localizer {
 public:
  Status localize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                  Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // With the scan alone (the camera is down or saw nothing): every node is a candidate, seeded by a
  // grid search over its area (laser_search.h), then the fine pose over all those seeds.
  Status localize_laser_only(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             Span<ParticleSnapshot> snapshots, LocalizationResult* out);

  // What the firmware answers with: localize(), or the laser alone over all nodes
  // (localize_laser_only) when the observation has no feature (the camera is down or saw nothing).
  // When features were seen but no object was recognized (localize() says kNoCandidates), the laser
  // alone gives its best guess too, marked nothing_recognized: an ambiguous answer that names a place,
  // never a localized one (a localized laser-only answer there turned ambiguous answers into wrong
  // places on generated office floors, office seed 3: 5 % -> 9 %; docs/decisions.md), or not_localized
  // when that guess explains too little of the scan (classify_answer(): the place is not in the map).
  // *fallback (optional) says whether it fell back, and why.
  enum class Fallback : std::uint8_t { kNone, kNoFeatures, kNothingRecognized };
  Status localize_with_fallback(const Map& map, const Observation& obs, const LocalizerConfig& config,
                                Span<ParticleSnapshot> snapshots, LocalizationResult* out,
                                Fallback* fallback);

  // The stages on their own (benchmarks, tests). Each validates its input.
  Status recognize(const Map& map, const Observation& obs, const LocalizerConfig& config,
                   RecognitionResult* out);
  Status coarse(const Map& map, const Observation& obs, const LocalizerConfig& config,
                const RecognitionResult& recognition, LocalizationResult* out);
  Status fine(const Map& map, const Observation& obs, const LocalizerConfig& config,
              Span<ParticleSnapshot> snapshots, LocalizationResult* out);

 private:
  void set_object_factors(const Map& map, const LocalizerConfig& config);
  Status research_locally(const Map& map, const Observation& obs, const LocalizerConfig& config,
                          Span<ParticleSnapshot> snapshots, LocalizationResult* out);
  std::uint16_t snapshots_of(const Map& map, const Observation& obs, const LocalizerConfig& config,
                             const FineSeed& seed, Span<ParticleSnapshot> snapshots);
  void settle(const Map& map, const Observation& obs, const LocalizerConfig& config, FinePoseResult fine,
              LocalizationResult* out);
  void choose_by_objects(const Map& map, const Observation& obs, const LocalizerConfig& config,
                         Span<ParticleSnapshot> snapshots, LocalizationResult* out);
  void check_conflicts(const Map& map, LocalizationResult* out) const;
  void check_object_poses(const Map& map, const Observation& obs, LocalizationResult* out) const;
  Status check_look_alikes(const Map& map, const Observation& obs, const LocalizerConfig& config,
                           LocalizationResult* out);

  Recognizer recognizer_;
  FinePoseEstimator fine_;
  RecognitionResult recognition_;
  StaticVector<FineSeed, kMaxFineSeeds> seeds_;
  StaticVector<FineSeed, 2 * kMaxFineSeeds> checked_places_;  // check_look_alikes()
  LaserGlobalSearch laser_search_;
  StaticVector<LaserSearchSeed, kMaxFineSeeds> laser_seeds_;
  LocalPoseSearch local_search_;
  StaticVector<Point3, kMaxCorrespondences> from_;
  StaticVector<Point3, kMaxCorrespondences> to_;
};

}  // namespace hybridloc::algo
