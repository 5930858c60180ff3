// What a localization answers, from the localizer's result: `localized` (one place, the samples
// converged into it), `ambiguous` (the samples did not converge into one place; the layout explains
// too little of the scan; recognized objects unique to another place put the robot there; every
// recognized object has a twin elsewhere; another place's layout fits as well and no object tells
// them apart; or, with the laser alone, another place's layout fits the scan almost as well) or
// `not_localized` (the localizer could not run: no map, no scan, invalid input; or nothing to
// recognize the place by: no object recognized, or the camera down, and the laser's best fit over
// every layout explains less than kUnmappedMaxInlierFraction of the scan: an unmapped place). A
// not_localized answer names no place.
// The firmware answers with it and the experiments report its rates, for both fine-pose variants.
#pragma once

#include <cstdint>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

enum class PlaceAnswer : std::uint8_t { kLocalized, kAmbiguous, kNotLocalized };

// Laser only: `localized` only when the runner-up node's best layout overlap is under this share of
// the chosen node's.
inline constexpr float kLaserOnlyMaxRunnerUpRatio = 0.9f;

// `localized` only when the chosen node's layout explains at least this fraction of the scan points
// at the pose (LocalizationResult::inlier_fraction, within 50 mm). Below it, most of what the lasers
// see is not in the map there (docs/decisions.md: measured on 7 worlds, it removed 6 of 7 wrong
// places and 2.5 % of the right answers).
inline constexpr float kMinLocalizedInlierFraction = 0.4f;

// Laser only (the camera down, or no object recognized): `not_localized`, the place not in the map, when
// the best fit of any layout (LocalizationResult::best_fit_inliers) explains less than this fraction of
// the scan. Measured (docs/decisions.md): the laser-only answers at mapped places of the 20 generated
// worlds explained at least 0.38 of the scan (78 answers), a round room not in the map 0.10. The reason
// strings of classify_answer() say "25 %".
inline constexpr float kUnmappedMaxInlierFraction = 0.25f;

// `status`: what localize() or localize_laser_only() returned. *reason (optional) gets a short
// sentence for ambiguous answers and status_message(status) for not_localized; "" when localized.
PlaceAnswer classify_answer(Status status, const LocalizationResult& result, const char** reason = nullptr);

const char* place_answer_name(PlaceAnswer a);  // "localized", "ambiguous", "not_localized"

}  // namespace hybridloc::algo
