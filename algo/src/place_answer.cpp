// classify_answer (place_answer.h).
#include "hybridloc/algo/place_answer.h"

namespace hybridloc::algo {

PlaceAnswer classify_answer(Status status, const LocalizationResult& result, const char** reason) {
  const char* why = "";
  PlaceAnswer a = PlaceAnswer::kLocalized;
  if (status != Status::kOk) {
    a = PlaceAnswer::kNotLocalized;
    why = status_message(status);
  } else if (result.laser_only && result.best_fit_inliers < kUnmappedMaxInlierFraction) {
    // Nothing to recognize the place by: no object, and no layout's best fit explains enough of the scan.
    a = PlaceAnswer::kNotLocalized;
    why = result.nothing_recognized
              ? "no object recognized, and no layout of the map explains 25 % of the scan: the place is not "
                "in the map"
              : "laser only, and no layout of the map explains 25 % of the scan: the place is not in the map";
  } else if (result.nothing_recognized) {
    a = PlaceAnswer::kAmbiguous;
    why = "no object recognized well enough for a pose: the place is the laser's best guess";
  } else if (!result.converged) {
    a = PlaceAnswer::kAmbiguous;
    why = "the samples did not converge into one place";
  } else if (result.inlier_fraction < kMinLocalizedInlierFraction) {
    a = PlaceAnswer::kAmbiguous;
    why = "the map's layout explains less than 40 % of the scan at this pose";
  } else if (result.objects_elsewhere) {
    a = PlaceAnswer::kAmbiguous;
    why = "objects unique to another place were recognized, and they put the robot elsewhere";
  } else if (result.object_disagrees) {
    a = PlaceAnswer::kAmbiguous;
    why = "a recognized object is seen more than 1 m from where this pose puts it: the layout may repeat";
  } else if (result.only_twins) {
    a = PlaceAnswer::kAmbiguous;
    why = "every recognized object has a twin at another place of the map: no object tells the places apart";
  } else if (result.look_alike) {
    a = PlaceAnswer::kAmbiguous;
    why = "another place's layout fits the scan as well, and no recognized object tells them apart";
  } else if (result.unseen) {
    a = PlaceAnswer::kAmbiguous;
    why = "no node's layout has seen where the robot stands: the map cannot confirm the pose";
  } else if (result.laser_only && result.runner_up_ratio > kLaserOnlyMaxRunnerUpRatio) {
    a = PlaceAnswer::kAmbiguous;
    why = "laser only: another place's layout fits the scan almost as well";
  }
  if (reason != nullptr) *reason = why;
  return a;
}

const char* place_answer_name(PlaceAnswer a) {
  switch (a) {
    case PlaceAnswer::kLocalized:
      return "localized";
    case PlaceAnswer::kAmbiguous:
      return "ambiguous";
    case PlaceAnswer::kNotLocalized:
      return "not_localized";
  }
  return "not_localized";
}

}  // namespace hybridloc::algo
