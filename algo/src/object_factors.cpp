// What the recognized objects say for each place (post_filter.h): the filter's factors, the steps'
// factors and the support for the answer's place.
#include <cmath>
#include <cstring>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/algo/post_filter.h"

namespace hybridloc::algo {

namespace {

bool is_seed_node(Span<const FineSeed> seeds, std::uint16_t node) {
  for (const FineSeed& s : seeds) {
    if (s.node == node) return true;
  }
  return false;
}

}  // namespace

void unique_object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds,
                           float evidence, float* factors) {
  for (std::size_t k = 0; k < kMaxNodes; ++k) factors[k] = 1.0f;
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    int unique = 0;
    for (std::uint16_t o : nr.common_objects) {
      // A twin (the same label at another place of the map, candidate or not) is no evidence for one place.
      // Without one, the label is one object at one place, whichever nodes saw it: evidence for that place.
      if (!map.has_twin(o)) ++unique;
    }
    factors[nr.node] = std::exp(evidence * static_cast<float>(unique));
  }
}

void object_factors(const Map& map, const RecognitionResult& rec, Span<const FineSeed> seeds, float evidence,
                    float* factors) {
  for (std::size_t k = 0; k < kMaxNodes; ++k) factors[k] = 1.0f;
  // u(N): how many of the recognized labels node N holds. A label held by several places (a twin, or
  // one object seen from two node points) raises each of them alike: evidence for all, never for one.
  int held[kMaxNodes] = {};  // a seed node without a recognition entry holds none
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    int labels = 0;
    for (std::size_t i = 0; i < nr.common_objects.size(); ++i) {
      const char* label = map.object(nr.common_objects[i]).label.text;
      bool again = false;  // the node holds two objects with this label: count the label once
      for (std::size_t j = 0; j < i && !again; ++j)
        again = std::strcmp(map.object(nr.common_objects[j]).label.text, label) == 0;
      labels += again ? 0 : 1;
    }
    held[nr.node] = labels;
  }
  int fewest = -1;
  for (const FineSeed& sd : seeds) {
    if (fewest < 0 || held[sd.node] < fewest) fewest = held[sd.node];
  }
  for (const NodeRecognition& nr : rec.nodes) {
    if (!is_seed_node(seeds, nr.node)) continue;
    factors[nr.node] = std::exp(evidence * static_cast<float>(held[nr.node] - fewest));
  }
}

void answer_support(const Map& map, const float* factors, const LocalizationResult& a, float* factor,
                    std::uint16_t* matched) {
  *factor = factors[a.node];
  *matched = 0;
  for (const CandidateReport& c : a.candidates) {
    const bool here = c.node == a.node || c.node == a.filter_node ||
                      (c.coarse_status == Status::kOk &&
                       same_place(map, a.node, a.pose, c.node, c.coarse.planar(), kConflictMm, kConflictDeg));
    if (!here) continue;
    if (factors[c.node] > *factor) *factor = factors[c.node];
    if (c.matched_points > *matched) *matched = c.matched_points;
  }
}

}  // namespace hybridloc::algo
