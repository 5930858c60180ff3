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

// A node point (the first mark of its name) or one of its stations, confirmed by its mark.
struct McapSweep {
  std::string node;
  std::uint32_t station = 0;
  std::size_t scan = 0;  // index into McapParsed::scans
  std::vector<McapView> views;
};

struct McapParsed {
  McapRecordingInfo info;
  std::vector<McapOdomPose> odom;  // by stamp
  std::vector<McapScan> scans;     // in file order
  std::vector<McapSweep> sweeps;   // in mark order
  std::size_t scan_channels = 0;   // channels on the scan topic
};

// Reads the whole file. `points`: decode the scans' points (else their stamps only). False (with
// "PATH: ...") when the file cannot be read or is not MCAP, or a message does not decode.
// `images`: keep the left images that come from compressed chunks (read_mcap_view_image).
bool parse_mcap(const std::string& path, const McapReadOptions& options, bool points, McapParsed* out,
                std::string* error, bool images = false);

// The mono8 pixels of a sensor_msgs/msg/Image message (its CDR bytes).
bool decode_mono8_image(const std::string& path, const std::vector<std::uint8_t>& data, int* width,
                        int* height, std::vector<std::uint8_t>* pixels, std::string* error);
// The mono8 image of the sensor_msgs/msg/Image message at [offset, offset + size) of the file.
bool read_mono8_image(const std::string& path, std::uint64_t offset, std::uint64_t size, int* width,
                      int* height, std::vector<std::uint8_t>* pixels, std::string* error);

}  // namespace hybridloc::mapping::detail
