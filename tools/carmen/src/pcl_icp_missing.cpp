// Linked when PCL was not found at configure time: the peer is unavailable.
#include "hybridloc/carmen/pcl_icp.h"

namespace hybridloc::carmen {

std::unique_ptr<Aligner> make_pcl_icp_aligner(const PclIcpOptions& /*options*/,
                                              std::string* unavailable_reason) {
  *unavailable_reason = "this build has no PCL (install libpcl-dev and re-run cmake)";
  return nullptr;
}

std::string pcl_version() {
  return "";
}

}  // namespace hybridloc::carmen
