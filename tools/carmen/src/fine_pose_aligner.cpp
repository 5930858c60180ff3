#include "hybridloc/carmen/fine_pose_aligner.h"

namespace hybridloc::carmen {

FinePoseAligner::FinePoseAligner(const algo::FinePoseConfig& config, Output output)
    : config_(config),
      output_(output),
      map_(std::make_unique<algo::Map>()),
      estimator_(std::make_unique<algo::FinePoseEstimator>()) {}

FinePoseAligner::~FinePoseAligner() = default;

std::string FinePoseAligner::name() const {
  return std::string(algo::fine_variant_name(config_.variant)) +
         (output_ == Output::kFilterPose ? "-filter" : "");
}

bool FinePoseAligner::set_reference(const std::vector<algo::Point2>& reference_mm, std::string* error) {
  map_->clear();
  Status s = map_->add_node("reference", Span<const algo::Point2>(reference_mm.data(), reference_mm.size()));
  if (s == Status::kOk) s = map_->finalize();
  if (s != Status::kOk) {
    *error = std::string("reference scan as a map node: ") + status_message(s);
    return false;
  }
  return true;
}

bool FinePoseAligner::align(const std::vector<algo::Point2>& query_mm, const algo::Pose2& guess,
                            algo::Pose2* estimate, std::string* error) {
  const algo::FineSeed seeds[1] = {algo::FineSeed{0, guess}};
  result_ = algo::FinePoseResult{};
  const Status s = estimator_->estimate(*map_, Span<const algo::FineSeed>(seeds),
                                        Span<const algo::Point2>(query_mm.data(), query_mm.size()), config_,
                                        Span<algo::ParticleSnapshot>(), &result_);
  // An estimate that ran out of iterations still carries the filter's pose.
  if (s != Status::kOk && s != Status::kNotConverged) {
    *error = std::string("fine pose: ") + status_message(s);
    return false;
  }
  *estimate = output_ == Output::kFilterPose ? result_.filter_pose : result_.pose;
  return true;
}

}  // namespace hybridloc::carmen
