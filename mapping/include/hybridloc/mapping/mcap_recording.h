// A mapping recording (recording.h) from an MCAP file: the firmware's own walk (record_start /
// record_node / record_stop) or any ROS 2 bag with a LaserScan, an Odometry and the views' topics.
// Topics, messages and what the reader keeps: docs/recording-format.md, "MCAP recordings". Host code:
// allocates; reads through hal::McapReader over a hal::FileByteSource.
//
// What read_mcap_recording makes of the file:
// - every /scan becomes a RecordedScan (the bins' points in the robot frame, mm), with the odometry
//   interpolated in the /odom stream at the scan's stamp; consecutive scans closer than 50 mm and 2 deg
//   by odometry are thinned to one (the scans of node marks are always kept). Without /odom (or with
//   options.odometry false) every scan says has_odometry = false.
// - each node point or station whose /hybridloc/node mark is in the file: its scan (the /scan with the
//   mark's stamp), its views (the ViewFeatures of that node and station, in recording order: the node
//   point's first, then station 1's, ...; this flattened index is the labels file's `view`), and their
//   features with their pixels. A sweep without its mark (a cut walk) is dropped.
// - a file cut short (kill -9, a full disk): everything up to its last complete record; info says the
//   file is not complete, why, and how many messages were recovered.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/stereo_geometry.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping {

struct McapTopicNames {
  std::string scan = "/scan";
  std::string odom = "/odom";
  std::string joints = "/pan_tilt/joint_states";
  std::string left_image = "/stereo/left/image_rect";
  std::string right_image = "/stereo/right/image_rect";
  std::string left_info = "/stereo/left/camera_info";
  std::string right_info = "/stereo/right/camera_info";
  std::string features = "/hybridloc/features";
  std::string node = "/hybridloc/node";
};

struct McapTopicInfo {
  std::string name;
  std::string type;         // the schema name ("sensor_msgs/msg/LaserScan"); empty without a schema
  std::uint64_t count = 0;  // messages read
};

struct McapRecordingInfo {
  std::vector<McapTopicInfo> topics;       // in the order the channels are declared
  std::uint64_t messages = 0;              // messages read (recovered, for an incomplete file)
  std::size_t nodes = 0;                   // node names with a mark
  std::size_t views = 0;                   // views of the marked node points and stations
  bool complete = false;                   // the Footer and the trailing magic are there (the summary too)
  std::string incomplete_reason;           // when not complete: why ("summary missing: ...")
  std::uint64_t start_ns = 0, end_ns = 0;  // first and last message log time
  std::uint64_t bytes_read = 0;            // up to the end of the last complete record
  std::uint64_t file_bytes = 0;
  std::string profile;  // the Header's ("ros2")
  std::string library;
  std::size_t compressed_chunks_read = 0;     // zstd / lz4 chunks decompressed
  std::size_t compressed_chunks_skipped = 0;  // chunks whose compression is not built in (named, skipped)
};

struct McapReadOptions {
  McapTopicNames topics;
  bool odometry = true;  // false: ignore /odom (the scans say has_odometry = false)
  bool thin = true;      // thin consecutive scans closer than 50 mm and 2 deg by odometry
  // A bag without ViewFeatures (another robot's): with a PCA-SIFT eigenspace file here, each view's
  // features are computed from its rectified pair (the left CameraInfo's K, the baseline from the
  // right's P[3] = -f B), as the firmware's camera does; a view is a JointState (pan, tilt) and the
  // image pair that follows it, a sweep the views before a NodeMark. Empty: such views are not made.
  std::string eigenspace_path;
  algo::CameraMount camera_mount;  // where the stereo head sits on the robot (for the 3D points)
};

// The topics, counts, times, nodes and views of a file. On failure (no such file, not MCAP): false and
// *error "PATH: what is wrong". A file cut short is not a failure: info->complete is false.
bool read_mcap_info(const std::string& path, McapRecordingInfo* info, std::string* error);

// The recording in the file (info may be null). On failure false, *error says why and *out is left
// unchanged: not MCAP, no scan topic, a message that does not decode ("PATH: /scan message 12 (log
// time N): ..."), a view whose node has no mark is dropped, not refused.
bool read_mcap_recording(const std::string& path, const McapReadOptions& options, Recording* out,
                         McapRecordingInfo* info, std::string* error);

// The left image of a node's view (flattened index as in Recording), mono8: width, height and
// width * height pixels, row after row. False when the node or view is not there or the view has no
// image (recorded with "images": false), *error says which.
bool read_mcap_view_image(const std::string& path, const std::string& node, std::size_t view, int* width,
                          int* height, std::vector<std::uint8_t>* pixels, std::string* error);
// The same with the topic names of a ROS 2 bag.
bool read_mcap_view_image(const std::string& path, const McapTopicNames& topics, const std::string& node,
                          std::size_t view, int* width, int* height, std::vector<std::uint8_t>* pixels,
                          std::string* error);

}  // namespace hybridloc::mapping
