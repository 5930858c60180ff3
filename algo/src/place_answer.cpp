// classify_answer (place_answer.h).
#include "hybridloc/algo/place_answer.h"

namespace hybridloc::algo {

PlaceAnswer classify_answer(Status status, const LocalizationResult& result, const char** reason) {
  const char* why = result.reason;
  PlaceAnswer a = result.answer;
  if (status != Status::kOk) {
    a = PlaceAnswer::kNotLocalized;
    why = status_message(status);
  }
  if (reason != nullptr) *reason = why != nullptr ? why : "";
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
