// What a localization answers, from the localizer's result: `localized` (one place, the samples
// converged into it and no veto fired), `ambiguous` (a veto of the post-filter table fired: the samples
// did not converge into one place, the layout explains too little of the scan, recognized objects put
// the robot elsewhere, every recognized object has a twin, another place's layout fits as well, the
// laser alone guessed ...; post_filter.h lists them in order) or `not_localized` (the localizer could
// not run: no map, no scan, invalid input; or nothing to recognize the place by and no layout explains
// enough of the scan: an unmapped place). A not_localized answer names no place.
// The firmware answers with it and the experiments report its rates, for both fine-pose variants.
#pragma once

#include <cstdint>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/post_filter.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// `status`: what localize() or localize_laser_only() returned. *reason (optional) gets the deciding
// veto's sentence for ambiguous answers (result.reason) and status_message(status) when the localizer
// could not run; "" when localized.
PlaceAnswer classify_answer(Status status, const LocalizationResult& result, const char** reason = nullptr);

const char* place_answer_name(PlaceAnswer a);  // "localized", "ambiguous", "not_localized"

}  // namespace hybridloc::algo
