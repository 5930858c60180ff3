// Recorder: the firmware's record mode (docs/firmware.md, `record_start` / `record_node` /
// `record_stop`), writing the mapping walk as an MCAP file of ROS 2 messages with hal::McapWriter
// (topics and message order: docs/recording-format.md, "MCAP recordings: the robot's own walk").
//
// The file is a RecordFile (the program's: a new file in its record directory through a fixed buffer,
// firmware/app/record_file.h). Every message is committed as a complete record; a write error (a full
// disk, a file-size limit) fails the recording at the last complete record and reason() says why;
// the service goes on without it. No heap: the scratch arrays of the messages are inside the object,
// the encode buffer is the caller's (static storage, firmware/app/storage.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/features.h"
#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/base/gray_image.h"
#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/mcap_writer.h"
#include "hybridloc/hal/odometry.h"
#include "hybridloc/hal/ros2_cdr.h"
#include "hybridloc/hal/scan_merger.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kRecordNameCapacity = 64;     // file name in the record dir, incl. the zero
inline constexpr std::size_t kRecordReasonCapacity = 160;  // why the recording failed, incl. the zero
inline constexpr std::size_t kRecordMaxNodes = 64;         // node names of one recording
inline constexpr std::size_t kRecordNodeNameCapacity = hal::kCdrNodeNameCapacity + 1;  // incl. the zero
inline constexpr std::size_t kRecordViewFeaturesMax = algo::kMaxSceneFeatures;         // features of one view

// The largest message the recorder encodes: one eye's image at the firmware's largest eye size, or a
// view's features at kRecordViewFeaturesMax.
constexpr std::size_t record_message_max_bytes(std::size_t eye_px) {
  const std::size_t image = hal::cdr_image_max_size(eye_px);
  const std::size_t features = hal::cdr_view_features_max_size(kRecordViewFeaturesMax, algo::kDescriptorDim);
  const std::size_t big = image > features ? image : features;
  return big > hal::kCdrLaserScanMaxSize ? big : hal::kCdrLaserScanMaxSize;
}

// Where a recording goes: a file created new (never replacing one), written through a buffer.
class RecordFile : public hal::ByteSink {
 public:
  // Creates `name` (already checked: no '/', not "." or ".."); kIoError with reason() when it cannot.
  virtual Status open(const char* name) = 0;
  // The bytes so far end a complete record: out to the file.
  virtual Status commit() = 0;
  virtual Status sync() = 0;  // commit() and fsync
  virtual Status close() = 0;
  // Why the last operation failed ("File too large", "No space left on device", "File exists", ...).
  virtual const char* reason() const = 0;
  virtual std::uint64_t bytes_durable() const = 0;  // the end of the last complete record committed

 protected:
  ~RecordFile() = default;
};

enum class RecordState : std::uint8_t { kIdle, kRecording, kFailed, kClosed };
const char* record_state_name(RecordState s);

// The recording's topics (channel id = index + 1).
enum class RecordTopic : std::uint8_t {
  kScan,
  kOdom,
  kJoints,
  kLeftImage,
  kRightImage,
  kLeftInfo,
  kRightInfo,
  kFeatures,
  kNode,
  kCount,
};
inline constexpr std::size_t kRecordTopicCount = static_cast<std::size_t>(RecordTopic::kCount);
const char* record_topic_name(RecordTopic t);

// One view of a node's sweep, with the features the service took there.
struct RecordView {
  std::uint64_t stamp_us = 0;
  const char* node = "";
  std::uint32_t station = 0;
  std::uint32_t view = 0;
  double pan_rad = 0.0;  // reached
  double tilt_rad = 0.0;
  Span<const algo::Feature> features;
  // Per feature: its keypoint's pixel and response (empty: the camera gives no pixels; the pixel is
  // then the feature's 3D point projected into the left image, the strength 0).
  Span<const float> u_px;
  Span<const float> v_px;
  Span<const float> strength;
};

// The rectified pair of a view and its geometry (CameraInfo).
struct RecordImages {
  const GrayImageRef* left = nullptr;
  const GrayImageRef* right = nullptr;
  algo::StereoCalibration geometry;
};

class Recorder {
 public:
  Recorder() = default;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // The file and the encode buffer (at least record_message_max_bytes of the eye size used).
  void attach(RecordFile* file, Span<std::uint8_t> message_buffer);
  bool attached() const { return file_ != nullptr; }

  // Opens `name` and writes the header, schemas and channels. kInvalidArgument while recording;
  // kDeviceUnavailable when not attached; the file's error otherwise (reason() says why).
  Status start(const char* name, bool with_images);
  // The summary and the footer; closes the file. The failure's status when the recording failed.
  Status stop();

  // /odom (when `pose` is not null) then /scan, both at stamp_us.
  Status scan(const hal::MergedScan& scan, std::uint64_t stamp_us, const hal::OdometryPose* pose);
  Status joints(std::uint64_t stamp_us, double pan_rad, double tilt_rad);
  Status image_pair(std::uint64_t stamp_us, const RecordImages& pair);
  Status view_features(const RecordView& view, const algo::StereoCalibration& geometry,
                       const algo::CameraMount& mount);
  // The NodeMark: `scan_stamp_us` the stamp of the node's scan, written at now_us; then sync.
  Status node_mark(std::uint64_t scan_stamp_us, std::uint64_t now_us, const char* node, std::uint32_t station,
                   std::uint32_t views);
  // The station the next record_node of `name` is (0 for a new name); kCapacityExceeded past
  // kRecordMaxNodes names. Counted once the mark is written (node_mark).
  Result<std::uint32_t> station_of(const char* name) const;
  void count_dropped() { ++dropped_; }

  RecordState state() const { return state_; }
  bool recording() const { return state_ == RecordState::kRecording; }
  bool images_on() const { return images_; }
  const char* name() const { return name_; }
  const char* reason() const { return reason_; }
  std::uint64_t messages() const { return messages_; }
  std::uint64_t topic_count(RecordTopic t) const { return counts_[static_cast<std::size_t>(t)]; }
  std::uint64_t bytes() const;
  std::size_t nodes() const { return node_count_; }
  std::uint32_t views() const { return views_; }
  std::uint32_t dropped() const { return dropped_; }

 private:
  Status declare();
  Status write(RecordTopic topic, std::uint64_t stamp_us, Result<std::size_t> encoded);
  Status fail(Status s, const char* what);
  Status camera_info(RecordTopic topic, std::uint64_t stamp_us, const char* frame, std::uint32_t width,
                     std::uint32_t height, const algo::StereoCalibration& g, double tx_m);
  void fill_feature_arrays(const RecordView& view, const algo::StereoCalibration& geometry,
                           const algo::CameraMount& mount);
  Span<std::uint8_t> buffer() const { return message_; }

  RecordFile* file_ = nullptr;
  Span<std::uint8_t> message_;
  std::optional<hal::McapWriter> writer_;
  RecordState state_ = RecordState::kIdle;
  bool images_ = true;
  char name_[kRecordNameCapacity] = {};
  char reason_[kRecordReasonCapacity] = {};
  std::uint64_t messages_ = 0;
  std::uint64_t counts_[kRecordTopicCount] = {};
  std::uint32_t sequence_[kRecordTopicCount] = {};
  std::uint64_t last_log_ns_ = 0;
  std::uint32_t views_ = 0;
  std::uint32_t dropped_ = 0;
  char node_names_[kRecordMaxNodes][kRecordNodeNameCapacity] = {};
  std::uint32_t node_stations_[kRecordMaxNodes] = {};  // marks written of each name
  std::size_t node_count_ = 0;

  // One message's arrays (a LaserScan's ranges; a view's features).
  float ranges_m_[hal::kScanBins] = {};
  float u_px_[kRecordViewFeaturesMax] = {};
  float v_px_[kRecordViewFeaturesMax] = {};
  float strength_[kRecordViewFeaturesMax] = {};
  double points_m_[3 * kRecordViewFeaturesMax] = {};
  float descriptors_[algo::kDescriptorDim * kRecordViewFeaturesMax] = {};
};

}  // namespace hybridloc::firmware
