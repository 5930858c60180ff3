// LocalizationService: the program that runs on the robot. boot() loads and verifies the map image
// into static storage and brings the board's devices up; handle() answers one JSON request line
// (docs/firmware.md lists the commands and every answer field). One localization: sweep the pan/tilt
// through the camera directions (settle, read back the reached angles), take the scene features of
// each view, merge the lasers' scans, run the Localizer, answer. Degraded modes are named in
// the answer ("degraded": [...]). All storage is inside the object: the program keeps one instance
// in static storage (firmware/app/storage.cpp); nothing allocates after boot.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/look_again.h"
#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/algo/observation.h"
#include "hybridloc/algo/place_answer.h"
#include "hybridloc/algo/tracker.h"
#include "hybridloc/base/math.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/camera_pipeline.h"
#include "hybridloc/firmware/json_request.h"
#include "hybridloc/firmware/json_writer.h"
#include "hybridloc/firmware/recorder.h"
#include "hybridloc/hal/odometry.h"
#include "hybridloc/hal/scan_merger.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kAnswerMaxBytes = 8192;    // one answer line
inline constexpr std::size_t kMaxViewDirections = 16;   // camera directions of one sweep
inline constexpr std::size_t kMapNameCapacity = 64;     // bytes incl. the zero
inline constexpr std::size_t kMapReasonCapacity = 160;  // why the map is not loaded, incl. the zero
inline constexpr std::size_t kMaxSkewRereads = 4;       // re-reads of the older unit when stamps differ
inline constexpr std::size_t kMaxStaleScans = 64;       // buffered scans dropped before a fresh one
inline constexpr double kReachedToleranceRad = 0.0087;  // 0.5 deg: read-back vs target after a move
inline constexpr std::size_t kLaserNoteCapacity = 96;   // "<units> down: <part> scan only", incl. the zero
inline constexpr std::uint32_t kIdleBackoffCalls = 50;  // idle() calls skipped after a failed recorded scan
// The sweep (service_sweep.cpp): it stops early when two answers in a row, each from the views taken
// so far, are `localized` at the same node and place, the last one decisive (its node a recognition
// candidate with at least kSweepMinMatchedPoints matched points, no other node more, confidence at least
// kSweepMinConfidence), and at least kSweepMinViews views are in.
inline constexpr std::size_t kSweepMinViews = 3;             // views before a sweep may stop
inline constexpr std::uint16_t kSweepMinMatchedPoints = 10;  // of the answer's node
inline constexpr float kSweepMinConfidence = 0.5f;           // of the answer
inline constexpr std::size_t kSweepFirstCheckView = 2;       // views before the first answer of the sweep
inline constexpr double kSweepAgreeMm = 50.0;         // two answers agree: places this close (map frame)
inline constexpr double kSweepAgreeRad = 0.035;       // ... and headings (2 deg)
inline constexpr double kMoveStartedRad = 0.0035;     // 0.2 deg: the read-back shows the move under way
inline constexpr std::uint32_t kMoveStartMaxMs = 50;  // at most this long for the move to get going
inline constexpr std::size_t kLookWhyCapacity = 240;  // the suggested motion's "why", incl. the zero

struct ServiceConfig {
  algo::LocalizerConfig localizer;
  std::uint32_t move_timeout_ms = 5000;     // one pan/tilt move, settle included
  std::uint32_t settle_ms = 100;            // after the mount reports the target reached
  std::uint32_t laser_timeout_ms = 1000;    // one scan
  std::uint32_t enable_timeout_ms = 10000;  // pan/tilt bring-up at boot
  std::uint32_t capture_timeout_ms = 2000;  // one stereo frame
  double pan_min_rad = -kPi;                // directions are wrapped into [min, max)
  // While recording: the command channel calls idle() when no request came for this long, and each
  // idle() records the lasers' newest merged scan.
  std::uint32_t record_scan_period_ms = 20;
};

// Counters the service reports in `health`.
struct ServiceCounters {
  std::uint32_t requests = 0;
  std::uint32_t malformed = 0;  // lines that were not a valid request
  std::uint32_t unknown = 0;    // valid requests with an unknown command
  std::uint32_t localizations = 0;
  std::uint32_t localized = 0;
  std::uint32_t ambiguous = 0;
  std::uint32_t not_localized = 0;
  std::uint32_t answers_too_long = 0;
  std::uint32_t views_failed = 0;      // camera directions that gave no features
  std::uint32_t moves_repeated = 0;    // pan/tilt moves of a sweep that failed and were tried again
  std::uint32_t scans_failed = 0;      // laser reads that failed
  std::uint32_t scans_skewed = 0;      // scan sets still too far apart in time after the re-reads
  std::uint32_t features_dropped = 0;  // scene features beyond kMaxSceneFeatures
  std::uint32_t track_updates = 0;     // `track` answers with a tracker update
  std::uint32_t track_lost = 0;        // of those, the ones that said `lost`
};

// Counters of the socket command channel (firmware/app/socket_server.h), reported in `health`.
struct ChannelCounters {
  std::uint32_t clients_accepted = 0;
  std::uint32_t clients_refused_full = 0;       // beyond the channel's capacity
  std::uint32_t clients_refused_peer = 0;       // a user the socket's mode does not allow (SO_PEERCRED)
  std::uint32_t clients_dropped_idle = 0;       // no byte for the idle limit
  std::uint32_t clients_dropped_slow_line = 0;  // a line unfinished for the line limit
  std::uint32_t clients_dropped_unread = 0;     // did not read their answers
};

// The camera path's files as the program read them (an error text says why one could not be read).
struct CameraFiles {
  Span<const std::uint8_t> eigenspace;
  const char* eigenspace_error = "";
  Span<const char> calibration;
  const char* calibration_error = "";
};

class LocalizationService {
 public:
  // `allocations` (may be null) returns the number of heap allocations since boot ended; the
  // firmware program counts them by interposing malloc and operator new.
  void set_allocation_probe(std::uint64_t (*allocations)()) { allocation_probe_ = allocations; }
  // The command channel's counters for `health` (may be null: all 0).
  void set_channel_counters(const ChannelCounters* counters) { channel_counters_ = counters; }
  // `cpu_us` (may be null: answers say cpu_ms null) returns the CPU time the calling thread has used,
  // microseconds; the firmware program reads CLOCK_THREAD_CPUTIME_ID.
  void set_cpu_clock(std::uint64_t (*cpu_us)()) { cpu_clock_ = cpu_us; }

  // Loads the map image (`map_error` non-empty: the file could not be read, say why) and starts
  // the board. Never fails as a whole: a missing map or device is reported in every answer.
  // `camera` is used when the board's camera delivers images (no FeatureCamera).
  void boot(Board& board, const ServiceConfig& config, const char* map_name,
            Span<const std::uint8_t> map_image, const char* map_error,
            const CameraFiles& camera = CameraFiles());

  // Answers one request line into `out` (one JSON object, no newline).
  void handle(Span<const char> line, JsonWriter& out);
  // The answer to a line longer than kRequestMaxBytes (the channel skipped it).
  void refuse_too_long(JsonWriter& out);
  bool stop_requested() const { return stop_; }

  bool map_loaded() const { return map_loaded_; }
  const ServiceCounters& counters() const { return counters_; }

  // Record mode (docs/firmware.md): where recordings go (the program's file in its record directory)
  // and the encode buffer (at least record_message_max_bytes(kEyeMaxWidthPx * kEyeMaxHeightPx)).
  // Without it record_start answers that the program cannot record.
  void set_record_file(RecordFile* file, Span<std::uint8_t> message_buffer) {
    recorder_.attach(file, message_buffer);
  }
  bool recording() const { return recorder_.recording(); }
  // How long the command channel may wait for a request before calling idle() (-1: for ever).
  int idle_wait_ms() const {
    return recorder_.recording() ? static_cast<int>(config_.record_scan_period_ms) : -1;
  }
  // Between requests: while recording, one merged scan (and its odometry) into the recording.
  void idle();

 private:
  void answer(JsonWriter& out);
  // One localization: collect the sensors, localize, write the answer.
  struct Outcome {
    Status status = Status::kOk;
    const char* reason = "";  // why not localized (or why only ambiguous)
    bool ran_localizer = false;
    algo::PlaceAnswer answer = algo::PlaceAnswer::kNotLocalized;
  };
  void localize(JsonWriter& out);
  // What every localize (plain or continued) starts with: counts it, clears the last one's views,
  // features and scan, starts the CPU clock; the board time it started.
  std::uint64_t begin_localization();
  const char* no_scan_reason() const;  // "no laser scan: ..." for the lasers this board has
  // The second look (service_look.cpp): `localize` with "continue":true.
  bool continues() const;
  void localize_continue(JsonWriter& out);
  // The odometry since the last answer: the request's motion_* fields, else the odometry feed.
  bool look_motion(algo::Pose2* motion, const char** source, const char** why);
  // After an answer: keep the state for a look (and the suggested motion), or drop it.
  void keep_look(const Outcome& o, bool continued);
  void drop_look(const char* why);
  void write_look(JsonWriter& out);
  void write_suggestion(JsonWriter& out);
  void collect();
  Outcome run_localizer();
  void count_answer(algo::PlaceAnswer answer);
  // The CPU time of this localization so far (the service thread's, less what the board's simulated
  // devices spent in it), microseconds; 0 without a CPU clock.
  std::uint64_t cpu_used_us() const;
  void write_answer(JsonWriter& out, const Outcome& o, std::uint64_t start_us);
  void write_place(JsonWriter& out);
  void write_covariance(JsonWriter& out);
  void write_candidates(JsonWriter& out, bool ran_localizer);
  void health(JsonWriter& out);
  void write_devices(JsonWriter& out);
  void write_camera(JsonWriter& out);
  void write_counters(JsonWriter& out);
  void sim_place(JsonWriter& out);
  void sim_fault(JsonWriter& out);
  void replay_goto(JsonWriter& out);
  void error(JsonWriter& out, const char* what, const char* detail);

  // Tracking after a localized answer (service_track.cpp).
  void start_tracking(algo::PlaceAnswer answer);
  void track(JsonWriter& out);
  bool track_motion(algo::Pose2* motion, const char** source, const char** problem);
  void write_track(JsonWriter& out, const algo::Pose2& motion, const char* source, std::uint64_t start_us);
  void write_lost(JsonWriter& out, const char* reason, std::uint64_t start_us);

  // Record mode (recorder_service.cpp).
  void record_start(JsonWriter& out);
  void record_node(JsonWriter& out);
  void record_stop(JsonWriter& out);
  void record_status(JsonWriter& out);
  void odom(JsonWriter& out);
  void write_recorder(JsonWriter& out);
  void write_record_counts(JsonWriter& out);
  // One merged scan and its odometry pose into the recording (fresh: measured after this call, as
  // after a move; otherwise the lasers' newest). *stamp_us: the scan's stamp. kOk when written.
  Status record_scan(bool fresh, std::uint64_t* stamp_us = nullptr);
  // The odometry pose at stamp_us: the board's, else the one the `odom` command fed; false: none.
  bool odometry_at(std::uint64_t stamp_us, hal::OdometryPose* out) const;
  // The views of a record_node sweep (collect_features calls it for each view it takes).
  void record_view(std::size_t k, double pan_rad, double tilt_rad);
  std::uint64_t next_stamp_us();  // the board's now, after the last stamp recorded
  const char* odometry_source() const;
  // record_node's answer when it could not record (the recording's failure, or `detail`).
  void record_refused(JsonWriter& out, const char* detail);

  void start_pan_tilt();
  // The sweep (service_sweep.cpp): every direction the mount reaches (or the one it points at when it
  // is down). Localizing: the directions in the order of least travel from where the mount stands, the
  // next move started before the view just taken is computed, cut short when the answer is decided
  // (sweep_); recording a node: direction 0, 1, ... one after the other, every view.
  void collect_features();
  // The directions of the sweep (pan angles in [pan_min, pan_min + 2 pi)) in the order taken.
  std::size_t plan_sweep(bool ordered, double (&pan_rad)[kMaxViewDirections]) const;
  // The mount at pan_rad (the move under way when `started`), settled; repeats a failed move once.
  // false: the mount failed (noted); the sweep goes on with the directions reached so far.
  bool reach_direction(double pan_rad, bool started);
  // One view: its features into view_features_ (the feature camera's, or the image pipeline's, in two
  // steps: capture, then extract while the mount moves on).
  Status capture_view(FeatureCamera* fc, double pan_rad, double tilt_rad);
  Status extract_view(FeatureCamera* fc, double pan_rad, double tilt_rad);
  void take_view_features();  // view_features_ into the observation
  // Starts a move and pumps the board until the drive is under way (or kMoveStartMaxMs passed).
  Status start_move(double pan_rad, double tilt_rad);
  // Waits for a started move to end, settles, checks the read-back.
  Status finish_move(double pan_rad, double tilt_rad);
  Status move_and_settle(double pan_rad, double tilt_rad);
  void wait_move_end();  // a move under way when the sweep stops: waited out (no settle)
  // After each view: the localizer on the views so far; true when the answer is decided (sweep_).
  bool sweep_decided();
  // result_'s node is a recognition candidate with at least kSweepMinMatchedPoints matched points, no
  // other node has more, and its confidence is at least kSweepMinConfidence.
  bool recognition_decisive() const;
  // The localize request's "sweep" ("fast", the default, or "full": the sweep as it was before it was
  // ordered and cut short) into sweep_; false (the error answered) for anything else.
  bool begin_sweep(JsonWriter& out);
  void collect_scan();
  // Reads a fresh scan of every laser (got[u]: unit u's is in scans_[u]); the number read.
  // fresh: measured after the call (fresh_scan); otherwise the newest one buffered (latest_scan).
  std::size_t read_lasers(bool (&got)[kMaxLasers], bool fresh = true);
  // Merges every unit's scan into merged_ (re-reading the older ones while the stamps are too far
  // apart); kOutOfRange when they stay apart.
  Status merge_all();
  std::size_t laser_count() const;
  void make_laser_notes();
  Status fresh_scan(hal::LaserScanner& laser, hal::LaserScan* scan);
  Status latest_scan(hal::LaserScanner& laser, hal::LaserScan* scan);
  // The merged scan of every laser into merged_ (with allow_single, one unit alone when the others
  // are down or the set stays skewed); kOk when there is one.
  Status merged_scan(bool fresh, bool allow_single);
  void note_degraded(const char* what);

  Board* board_ = nullptr;
  ServiceConfig config_;
  std::uint64_t (*allocation_probe_)() = nullptr;
  const ChannelCounters* channel_counters_ = nullptr;
  std::uint64_t (*cpu_clock_)() = nullptr;
  std::uint64_t cpu_start_us_ = 0;      // the CPU clock when the localization began
  std::uint64_t sim_cpu_start_us_ = 0;  // Board::simulated_cpu_us() then

  // The map and the localizer: megabytes, static with the service.
  algo::Map map_;
  algo::MapImageDecoder decoder_;
  bool map_loaded_ = false;
  std::uint32_t map_bytes_ = 0;
  char map_name_[kMapNameCapacity] = {};
  char map_reason_[kMapReasonCapacity] = {};
  algo::Localizer localizer_;
  algo::Observation observation_;
  algo::LocalizationResult result_;
  algo::ParticleSnapshot final_samples_[1];
  // Tracking (service_track.cpp): a few KB.
  algo::Tracker tracker_;
  algo::TrackResult track_result_;
  hal::OdometryPose track_odometry_;  // the odometry pose at the last localized or track answer
  bool track_has_odometry_ = false;

  hal::ScanMerger merger_;
  hal::LaserScan scans_[kMaxLasers];
  hal::MergedScan merged_;
  StaticVector<algo::Feature, algo::kMaxSceneFeatures> view_features_;
  CameraPipeline camera_;                           // the image path (about 15 MB)
  char camera_reason_[kCameraReasonCapacity] = {};  // why the image path is not ready

  JsonRequest request_;
  ServiceCounters counters_;
  bool stop_ = false;
  // Per-localization notes for the answer.
  StaticVector<const char*, 8> degraded_;
  std::uint8_t views_taken_ = 0;
  // The sweep of the localization under way (service_sweep.cpp).
  struct SweepState {
    bool fast = false;      // "sweep":"fast": ordered, overlapped, cut short when decided
    bool may_stop = false;  // fast, with a map
    std::uint8_t planned = 0;
    std::uint8_t answers = 0;  // localizer runs on the views so far
    bool have_last = false;    // the last run answered localized: its node and place
    std::uint16_t last_node = 0;
    algo::Pose2 last_map_pose;
    bool decided = false;  // cut short: `outcome` and result_ are the answer
    Outcome outcome;
    std::uint64_t move_started_us = 0;
    std::uint32_t moves_failed_before = 0;  // the mount's count when the move started
  };
  SweepState sweep_;
  bool laser_ok_[kMaxLasers] = {};
  // Per unit: the degraded note when its scan is the only one used.
  char laser_only_note_[kMaxLasers][kLaserNoteCapacity] = {};

  // The second look (service_look.cpp): the kept state, the odometry at the last answer, what the
  // answer says about the look and the suggested motion.
  algo::LookAgain look_;
  algo::LookReport look_report_;
  algo::SuggestedMotion suggestion_;
  bool has_suggestion_ = false;
  bool continued_ = false;  // the answer being written comes from a look
  const char* look_motion_source_ = "";
  hal::OdometryPose look_odometry_;
  bool look_has_odometry_ = false;
  const char* look_state_ = "no earlier answer to continue: localize first";
  char look_why_[kLookWhyCapacity] = {};

  // Record mode: the recording, the poses of the `odom` command, the sweep's per-view state.
  Recorder recorder_;
  hal::OdometryBuffer odometry_;
  bool sweep_records_ = false;  // collect_features is recording a node's views
  const char* sweep_node_ = "";
  std::uint32_t sweep_station_ = 0;
  std::uint32_t sweep_features_ = 0;
  Status sweep_status_ = Status::kOk;  // the first recording error of the sweep
  std::uint64_t last_stamp_us_ = 0;
  std::uint32_t idle_backoff_ = 0;  // idle() calls still to skip
  StaticVector<std::uint16_t, algo::kMaxSceneFeatures> keypoint_of_;
  float view_u_px_[algo::kMaxSceneFeatures] = {};
  float view_v_px_[algo::kMaxSceneFeatures] = {};
  float view_strength_[algo::kMaxSceneFeatures] = {};
};

}  // namespace hybridloc::firmware
