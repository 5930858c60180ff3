// The localizer's fine-pose stage as an Aligner: the reference scan becomes the
// spatial layout of a one-node map (Map::clear, add_node, finalize: the setup), and
// FinePoseEstimator::estimate runs from one seed {node 0, guess}. Host code: the
// map and the estimator (megabytes) are allocated once, at construction.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hybridloc/algo/fine_pose.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/carmen/eval.h"

namespace hybridloc::carmen {

class FinePoseAligner : public Aligner {
 public:
  // Which pose of the result align() returns: the stage's answer, or (an ablation) the
  // filter's eq. 12 estimate before the kDefault refinement.
  enum class Output { kPose, kFilterPose };

  // Name: the variant's name ("default" or "paper"), with "-filter" for Output::kFilterPose.
  explicit FinePoseAligner(const algo::FinePoseConfig& config, Output output = Output::kPose);
  ~FinePoseAligner() override;

  std::string name() const override;
  bool set_reference(const std::vector<algo::Point2>& reference_mm, std::string* error) override;
  bool align(const std::vector<algo::Point2>& query_mm, const algo::Pose2& guess, algo::Pose2* estimate,
             std::string* error) override;

  const algo::FinePoseConfig& config() const { return config_; }
  // The full result of the last align() (iterations, convergence, confidence).
  const algo::FinePoseResult& last_result() const { return result_; }
  const algo::Map& map() const { return *map_; }

 private:
  algo::FinePoseConfig config_;
  Output output_;
  std::unique_ptr<algo::Map> map_;
  std::unique_ptr<algo::FinePoseEstimator> estimator_;
  algo::FinePoseResult result_;
};

}  // namespace hybridloc::carmen
