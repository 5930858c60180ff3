// The one pass over an MCAP recording behind mcap_recording.h: what each topic gave, before the
// Recording is assembled. Private to the mapping layer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/mapping/mcap_recording.h"
#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping::detail {

struct McapOdomPose {
  std::uint64_t stamp_ns = 0;
  algo::Pose2 pose;  // odom -> base_link, mm and rad
};

struct McapScan {
  std::uint64_t stamp_ns = 0;  // header stamp
  std::vector<algo::Point2> points_mm;
  bool marked = false;  // a node mark names its stamp
};

struct McapView {
  std::uint64_t stamp_ns = 0;
  std::uint32_t view = 0;  // index in its sweep as recorded
  double pan_rad = 0.0, tilt_rad = 0.0;
  std::vector<RecordedFeature> features;  // view index not set yet
  // The left image message recorded with this view (size 0: none).
  std::uint64_t left_image_offset = 0;
  std::uint64_t left_image_size = 0;
  std::vector<std::uint8_t> left_image_cdr;  // the message itself when it was in a compressed chunk
};

// A recorded image message: where it is in the file, or its bytes when it came from a compressed chunk.
struct McapImageRef {
  std::uint64_t offset = 0, size = 0;  // size 0: none
  std::vector<std::uint8_t> cdr;
};

// A view of a bag without ViewFeatures: the pan/tilt angles, the rectified pair and its calibration.
struct McapImageView {
  double pan_rad = 0.0, tilt_rad = 0.0;
  McapImageRef left, right;
  double focal_px = 0.0, focal_y_px = 0.0, cx_px = 0.0, cy_px = 0.0;  // the left CameraInfo's K
  double baseline_mm = 0.0;                                           // -P[3] / P[0] of the right CameraInfo
};

// A node point (the first mark of its name) or one of its stations, confirmed by its mark.
struct McapSweep {
  std::string node;
  std::uint32_t station = 0;
  std::size_t scan = 0;  // index into McapParsed::scans
  std::vector<McapView> views;
  std::vector<McapImageView> image_views;  // its image pairs (collected only when asked for)
};

struct McapParsed {
  McapRecordingInfo info;
  std::vector<McapOdomPose> odom;    // by stamp
  std::vector<McapScan> scans;       // in file order
  std::vector<McapSweep> sweeps;     // in mark order
  std::size_t scan_channels = 0;     // channels on the scan topic
  std::size_t feature_messages = 0;  // ViewFeatures read
};

// Reads the whole file. `points`: decode the scans' points (else their stamps only). False (with
// "PATH: ...") when the file cannot be read or is not MCAP, or a message does not decode.
// `images`: keep the left images that come from compressed chunks (read_mcap_view_image). With
// options.eigenspace_path set, the image pairs of each sweep are collected too (McapSweep::image_views).
bool parse_mcap(const std::string& path, const McapReadOptions& options, bool points, McapParsed* out,
                std::string* error, bool images = false);

// The mono8 pixels of a sensor_msgs/msg/Image message (its CDR bytes).
bool decode_mono8_image(const std::string& path, const std::vector<std::uint8_t>& data, int* width,
                        int* height, std::vector<std::uint8_t>* pixels, std::string* error);
// The mono8 image of the sensor_msgs/msg/Image message at [offset, offset + size) of the file.
bool read_mono8_image(const std::string& path, std::uint64_t offset, std::uint64_t size, int* width,
                      int* height, std::vector<std::uint8_t>* pixels, std::string* error);

}  // namespace hybridloc::mapping::detail
