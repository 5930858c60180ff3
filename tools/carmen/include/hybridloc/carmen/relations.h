// Ground-truth relations of the SLAM benchmark (Kümmerle et al. 2009) and their
// matching to the scans of a log. Host code.
//
// Relations file: one relation a line, "t1 t2 x y z roll pitch yaw": the pose of the
// scan taken at t2 in the frame of the scan taken at t1 (metres, radians; absolute
// time stamps in seconds). '#' lines and blank lines are comments.
#pragma once

#include <cstddef>
#include <istream>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/carmen/log.h"

namespace hybridloc::carmen {

struct Relation {
  double t1_s = 0.0;
  double t2_s = 0.0;
  double x_m = 0.0;  // pose of t2 in the frame of t1
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  std::size_t line = 0;  // 1-based line in the relations file

  // The planar part in mm and rad: {t2} in {t1}.
  algo::Pose2 planar() const {
    return algo::Pose2{1000.0 * x_m, 1000.0 * y_m, algo::wrap_angle_rad(yaw_rad)};
  }
};

// On error returns false and fills `error`; `out` keeps the relations read before the bad line.
bool parse_relations(std::istream& in, const std::string& source, std::vector<Relation>* out,
                     ParseError* error);
bool read_relations(const std::string& path, std::vector<Relation>* out, ParseError* error);

struct MatchOptions {
  double time_offset_s = 0.0;  // added to the log's scan time stamps to get the relations' time base
  double tolerance_s = 0.006;  // a relation end matches the nearest scan within this much
};

// A relation whose two ends are two different scans of the log.
struct ScanPair {
  std::size_t relation = 0;        // index into the relations
  std::size_t reference_scan = 0;  // scan at t1: the node's spatial layout
  std::size_t query_scan = 0;      // scan at t2: the robot's scan
  algo::Pose2 truth;               // {query sensor} in {reference sensor}, mm and rad
};

struct MatchResult {
  std::size_t relations = 0;    // relations examined
  std::size_t matched = 0;      // both ends matched a scan
  std::size_t same_scan = 0;    // of those, both ends on the same scan (skipped)
  std::vector<ScanPair> pairs;  // matched - same_scan pairs, in relation order
};

// The same relative pose from the log's own laser poses (GMapping-corrected in the
// benchmark's logs): {query} in {reference}, mm and rad. A diagnostic: where it disagrees
// with the relation, the relation or the log is wrong for that pair.
algo::Pose2 log_relative_pose(const std::vector<LaserScan>& scans, const ScanPair& pair);

// Matches each end of each relation to the scan whose ipc_timestamp + time_offset_s is
// nearest (ties: the earlier scan in the log), if within tolerance_s.
MatchResult match_relations(const std::vector<LaserScan>& scans, const std::vector<Relation>& relations,
                            const MatchOptions& options);

}  // namespace hybridloc::carmen
