// The peer method: PCL's pcl::IterativeClosestPoint on the 2D points as
// pcl::PointXYZ with z = 0, in metres. Built only when PCL is found; otherwise
// make_pcl_icp_aligner() says why it is unavailable. Host code, this tool only.
//
// Timing is comparable with the fine pose: the reference cloud's kd-tree is built
// in set_reference() (setup, like Map::finalize) and reused by align().
#pragma once

#include <memory>
#include <string>

#include "hybridloc/carmen/eval.h"

namespace hybridloc::carmen {

inline constexpr const char* kPclIcpName = "pcl-icp";

struct PclIcpOptions {
  double max_correspondence_mm = 500.0;
  int max_iterations = 50;
};

// Null, with the reason in `unavailable_reason`, when this build has no PCL.
std::unique_ptr<Aligner> make_pcl_icp_aligner(const PclIcpOptions& options, std::string* unavailable_reason);

// "PCL 1.13.0", or "" when this build has no PCL.
std::string pcl_version();

}  // namespace hybridloc::carmen
