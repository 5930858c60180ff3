// The built-in post-filter table (post_filter.h) and the vetoes' sentences, which cite the thresholds
// of tuning.h rather than retype them.
#include <cstddef>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

// A sentence put together once, in static storage (no heap, no stdio).
class Sentence {
 public:
  Sentence& operator<<(const char* s) {
    while (*s != '\0' && size_ + 1 < kCapacity) text_[size_++] = *s++;
    text_[size_] = '\0';
    return *this;
  }
  Sentence& operator<<(long v) {
    char digits[24];
    std::size_t n = 0;
    const bool negative = v < 0;
    unsigned long u = negative ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do {
      digits[n++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0 && n < sizeof digits);
    if (negative) *this << "-";
    while (n > 0 && size_ + 1 < kCapacity) text_[size_++] = digits[--n];
    text_[size_] = '\0';
    return *this;
  }
  const char* text() const { return text_; }

 private:
  static constexpr std::size_t kCapacity = 160;
  char text_[kCapacity] = {};
  std::size_t size_ = 0;
};

long percent(float fraction) {
  return static_cast<long>(100.0f * fraction + 0.5f);
}

const char* unmapped_reason(const LocalizationResult& a) {
  static const Sentence guessed = Sentence() << "no object recognized, and no layout of the map explains "
                                             << percent(kUnmappedMaxInlierFraction)
                                             << " % of the scan: the place is not in the map";
  static const Sentence laser = Sentence() << "laser only, and no layout of the map explains "
                                           << percent(kUnmappedMaxInlierFraction)
                                           << " % of the scan: the place is not in the map";
  return a.fallback == Fallback::kNothingRecognized ? guessed.text() : laser.text();
}

const char* guessed_reason(const LocalizationResult&) {
  return "no object recognized well enough for a pose: the place is the laser's best guess";
}

const char* not_converged_reason(const LocalizationResult&) {
  return "the samples did not converge into one place";
}

const char* layout_floor_reason(const LocalizationResult&) {
  static const Sentence s = Sentence()
                            << "the map's layout explains less than " << percent(kMinLocalizedInlierFraction)
                            << " % of the scan at this pose";
  return s.text();
}

const char* objects_elsewhere_reason(const LocalizationResult&) {
  return "objects unique to another place were recognized, and they put the robot elsewhere";
}

const char* object_misplaced_reason(const LocalizationResult&) {
  static_assert(static_cast<long>(kObjectMisplacedMm) % 1000 == 0, "the sentence gives whole metres");
  static const Sentence s = Sentence() << "a recognized object is seen more than "
                                       << static_cast<long>(kObjectMisplacedMm) / 1000
                                       << " m from where this pose puts it: the layout may repeat";
  return s.text();
}

const char* only_twins_reason(const LocalizationResult&) {
  return "every recognized object has a twin at another place of the map: no object tells the places apart";
}

const char* look_alike_reason(const LocalizationResult&) {
  return "another place's layout fits the scan as well, and no recognized object tells them apart";
}

const char* unseen_reason(const LocalizationResult&) {
  return "no node's layout has seen where the robot stands: the map cannot confirm the pose";
}

const char* runner_up_reason(const LocalizationResult&) {
  return "laser only: another place's layout fits the scan almost as well";
}

constexpr std::uint8_t kAny = kScopeAnyAnswer;
constexpr std::uint8_t kConverged = kScopeConverged;
constexpr std::uint8_t kDefaultOnly = kScopeDefaultVariant;

}  // namespace

// Refiners first, then the vetoes in the order of their priority (the first that fires decides).
const PostFilterStep kPostFilterSteps[kPostFilterStepCount] = {
    {"region_handoff", StepKind::kRefiner, StepDefault::kOn, kAny, hand_over_region, nullptr,
     AmbiguityReason::kNone, PlaceAnswer::kLocalized, nullptr,
     "the node is where the samples converged, not the node whose area holds the pose"},
    {"object_choice", StepKind::kRefiner, StepDefault::kOn, kScopeObjects | kDefaultOnly, choose_by_objects,
     nullptr, AmbiguityReason::kNone, PlaceAnswer::kLocalized, nullptr,
     "the filter's place stands where unique objects put the robot at a look-alike one"},
    {"local_search", StepKind::kRefiner, StepDefault::kOn, kScopeObjects | kConverged | kDefaultOnly,
     search_locally, nullptr, AmbiguityReason::kNone, PlaceAnswer::kLocalized, nullptr,
     "a converged pose that explains little of the scan stands, without a look around it"},
    {"laser_guess", StepKind::kRefiner, StepDefault::kOn, kScopeNoCandidates, guess_by_laser, nullptr,
     AmbiguityReason::kNone, PlaceAnswer::kLocalized, nullptr,
     "no place is named when no object is recognized, instead of the laser's guess"},
    {"unmapped", StepKind::kVeto, StepDefault::kAlways, kScopeLaserOnly, nullptr, veto_unmapped,
     AmbiguityReason::kUnmapped, PlaceAnswer::kNotLocalized, unmapped_reason, ""},
    {"guessed", StepKind::kVeto, StepDefault::kAlways, kScopeLaserOnly, nullptr, veto_guessed,
     AmbiguityReason::kNothingRecognized, PlaceAnswer::kAmbiguous, guessed_reason, ""},
    {"not_converged", StepKind::kVeto, StepDefault::kAlways, kAny, nullptr, veto_not_converged,
     AmbiguityReason::kNotConverged, PlaceAnswer::kAmbiguous, not_converged_reason, ""},
    {"layout_floor", StepKind::kVeto, StepDefault::kAlways, kAny | kConverged, nullptr, veto_layout_floor,
     AmbiguityReason::kLayoutFloor, PlaceAnswer::kAmbiguous, layout_floor_reason, ""},
    {"conflict", StepKind::kVeto, StepDefault::kOn, kScopeObjects | kConverged | kDefaultOnly, nullptr,
     veto_objects_elsewhere, AmbiguityReason::kObjectsElsewhere, PlaceAnswer::kAmbiguous,
     objects_elsewhere_reason,
     "a converged answer is localized even when unique objects put the robot elsewhere"},
    {"object_pose", StepKind::kVeto, StepDefault::kOn, kScopeObjects | kConverged | kDefaultOnly, nullptr,
     veto_object_misplaced, AmbiguityReason::kObjectMisplaced, PlaceAnswer::kAmbiguous,
     object_misplaced_reason,
     "a converged answer is localized even when a recognized object puts the robot elsewhere"},
    {"twins", StepKind::kVeto, StepDefault::kOn, kScopeObjects | kConverged | kDefaultOnly, nullptr,
     veto_only_twins, AmbiguityReason::kOnlyTwins, PlaceAnswer::kAmbiguous, only_twins_reason,
     "a converged answer is localized even when every recognized object has a twin elsewhere"},
    {"look_alike", StepKind::kVeto, StepDefault::kOn, kAny | kConverged | kDefaultOnly, nullptr,
     veto_look_alike, AmbiguityReason::kLookAlike, PlaceAnswer::kAmbiguous, look_alike_reason,
     "a converged answer is localized even where another place's layout fits as well"},
    {"unseen", StepKind::kVeto, StepDefault::kOn, kAny | kConverged | kDefaultOnly, nullptr, veto_unseen,
     AmbiguityReason::kUnseen, PlaceAnswer::kAmbiguous, unseen_reason,
     "a converged answer is localized even where no node's layout has seen the robot's position"},
    {"runner_up", StepKind::kVeto, StepDefault::kAlways, kScopeLaserOnly, nullptr, veto_runner_up,
     AmbiguityReason::kLaserRunnerUp, PlaceAnswer::kAmbiguous, runner_up_reason, ""},
};

}  // namespace hybridloc::algo
