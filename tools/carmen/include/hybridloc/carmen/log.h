// Reader of CARMEN laser logs (text format, one message a line). Host code.
//
// Messages read (fields after the tag, whitespace separated):
//   PARAM  name value [host timestamp]
//   FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp
//   RLASER the same, for the rear laser
//   ODOM   x y theta tv rv accel ipc_timestamp host logger_timestamp
// Ranges and positions in metres, angles in radians, times in seconds. The beam
// count n must be 180, 181, 360 or 361 (the counts whose angular step is defined,
// scan_points.h). Lines starting with '#' and blank lines are comments; other
// messages (NEFF, SYNC, TRUEPOS, ...) are counted and skipped. A malformed line of
// a message that is read stops the reader with an error naming its line number.
#pragma once

#include <cstddef>
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace hybridloc::carmen {

struct ParseError {
  std::string source;    // file name, or what the caller passed
  std::size_t line = 0;  // 1-based; 0 when the error is not about one line (an unreadable file)
  std::string message;
  // "source:line: message".
  std::string to_string() const;
};

struct Param {
  std::string name;
  std::string value;
  std::size_t line = 0;
};

// One FLASER (front) or RLASER (rear) line.
struct LaserScan {
  std::vector<float> ranges_m;  // beam i of n at the angle of scan_points.h, right to left
  double x_m = 0.0;             // laser pose in the log's world frame (corrected in *-corrected / gfs logs)
  double y_m = 0.0;
  double theta_rad = 0.0;
  double odom_x_m = 0.0;  // raw odometry pose at the scan
  double odom_y_m = 0.0;
  double odom_theta_rad = 0.0;
  double ipc_timestamp_s = 0.0;  // the scan's time stamp (used to match relations)
  std::string host;
  double logger_timestamp_s = 0.0;
  std::size_t line = 0;  // 1-based line in the log
};

struct Odometry {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
  double tv_m_s = 0.0;    // translational velocity
  double rv_rad_s = 0.0;  // rotational velocity
  double accel_m_s2 = 0.0;
  double ipc_timestamp_s = 0.0;
  std::string host;
  double logger_timestamp_s = 0.0;
  std::size_t line = 0;
};

struct Log {
  std::vector<Param> params;
  std::vector<LaserScan> scans;       // FLASER, in file order
  std::vector<LaserScan> rear_scans;  // RLASER, in file order
  std::vector<Odometry> odometry;
  std::size_t lines = 0;                                // lines read
  std::size_t comment_lines = 0;                        // '#' and blank lines
  std::map<std::string, std::size_t> skipped_messages;  // tag -> count, messages not read

  // The last PARAM with this name, or null.
  const Param* param(const std::string& name) const;
};

// Reads a whole log from `in`. On error returns false, fills `error` (source =
// `source`) and leaves `out` holding the lines read before the bad one.
bool parse_log(std::istream& in, const std::string& source, Log* out, ParseError* error);

// Reads a log file; a name ending in ".gz" is decompressed first (when the tool
// was built with zlib, else a clear error).
bool read_log(const std::string& path, Log* out, ParseError* error);

// True when this build reads ".gz" logs (zlib was found).
bool gzip_supported();

}  // namespace hybridloc::carmen
