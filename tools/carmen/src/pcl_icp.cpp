// The PCL ICP peer (compiled only when PCL is found). PCL headers are included as
// SYSTEM headers; this file sees neither algo's Eigen hook nor its flags.
#include "hybridloc/carmen/pcl_icp.h"

#include <pcl/pcl_config.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <exception>

namespace hybridloc::carmen {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr to_cloud_m(const std::vector<algo::Point2>& points_mm) {
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(points_mm.size());
  for (const algo::Point2& p : points_mm)
    cloud->push_back(pcl::PointXYZ(p.x_mm * 1e-3f, p.y_mm * 1e-3f, 0.0f));
  return cloud;
}

class PclIcpAligner : public Aligner {
 public:
  explicit PclIcpAligner(const PclIcpOptions& options) : tree_(new pcl::search::KdTree<pcl::PointXYZ>) {
    icp_.setMaxCorrespondenceDistance(options.max_correspondence_mm * 1e-3);
    icp_.setMaximumIterations(options.max_iterations);
  }

  std::string name() const override { return kPclIcpName; }

  bool set_reference(const std::vector<algo::Point2>& reference_mm, std::string* error) override {
    if (reference_mm.empty()) {
      *error = "pcl-icp: empty reference scan";
      return false;
    }
    try {
      target_ = to_cloud_m(reference_mm);
      icp_.setInputTarget(target_);
      tree_->setInputCloud(target_);
      icp_.setSearchMethodTarget(tree_, true);  // built here, reused by align()
    } catch (const std::exception& e) {
      *error = std::string("pcl-icp: ") + e.what();
      return false;
    }
    return true;
  }

  bool align(const std::vector<algo::Point2>& query_mm, const algo::Pose2& guess, algo::Pose2* estimate,
             std::string* error) override {
    if (query_mm.empty()) {
      *error = "pcl-icp: empty query scan";
      return false;
    }
    try {
      icp_.setInputSource(to_cloud_m(query_mm));
      const float c = static_cast<float>(std::cos(guess.theta_rad));
      const float s = static_cast<float>(std::sin(guess.theta_rad));
      Eigen::Matrix4f initial = Eigen::Matrix4f::Identity();
      initial(0, 0) = c;
      initial(0, 1) = -s;
      initial(1, 0) = s;
      initial(1, 1) = c;
      initial(0, 3) = static_cast<float>(guess.x_mm * 1e-3);
      initial(1, 3) = static_cast<float>(guess.y_mm * 1e-3);
      icp_.align(aligned_, initial);
      const Eigen::Matrix4f t = icp_.getFinalTransformation();
      // Not converged (iterations used up) still leaves ICP's last transform: scored like any estimate.
      *estimate = algo::Pose2{1000.0 * t(0, 3), 1000.0 * t(1, 3), std::atan2(t(1, 0), t(0, 0))};
    } catch (const std::exception& e) {
      *error = std::string("pcl-icp: ") + e.what();
      return false;
    }
    return true;
  }

 private:
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp_;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree_;
  Cloud::Ptr target_;
  Cloud aligned_;
};

}  // namespace

std::unique_ptr<Aligner> make_pcl_icp_aligner(const PclIcpOptions& options,
                                              std::string* /*unavailable_reason*/) {
  return std::make_unique<PclIcpAligner>(options);
}

std::string pcl_version() {
  return std::string("PCL ") + PCL_VERSION_PRETTY;
}

}  // namespace hybridloc::carmen
