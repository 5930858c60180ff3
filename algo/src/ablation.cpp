// ablate() (ablation.h).
#include "hybridloc/algo/ablation.h"

#include <cstring>

namespace hybridloc::algo {

namespace {

// The fine pose's own switches: not steps after the filter, but ablatable all the same.
struct FineSwitch {
  AblationInfo info;
  void (*off)(LocalizerConfig*);
};

const FineSwitch kFineSwitches[] = {
    {{"object_evidence", "the laser alone picks among the candidate nodes"},
     [](LocalizerConfig* c) { c->object_evidence = 0.0f; }},
    {{"seed_handoff", "only the recognized nodes are seeded, not the node whose area holds a coarse pose"},
     [](LocalizerConfig* c) { c->seed_handoff = false; }},
    {{"one_place", "samples must gather in one node to converge, even at one place of the map"},
     [](LocalizerConfig* c) { c->fine.one_place = false; }},
};
constexpr std::size_t kFineSwitchCount = sizeof(kFineSwitches) / sizeof(kFineSwitches[0]);

bool ablatable(const PostFilterStep& s) {
  return s.by_default != StepDefault::kAlways;
}

}  // namespace

std::size_t ablation_count(Span<const PostFilterStep> steps) {
  std::size_t n = kFineSwitchCount;
  for (const PostFilterStep& s : steps) n += ablatable(s) ? 1 : 0;
  return n;
}

AblationInfo ablation_at(std::size_t i, Span<const PostFilterStep> steps) {
  if (i < kFineSwitchCount) return kFineSwitches[i].info;
  std::size_t k = kFineSwitchCount;
  for (const PostFilterStep& s : steps) {
    if (!ablatable(s)) continue;
    if (k++ == i) return AblationInfo{s.name, s.when_off};
  }
  return AblationInfo{"", ""};
}

bool ablate(const char* name, LocalizerConfig* config) {
  if (name == nullptr || config == nullptr) return false;
  for (const FineSwitch& f : kFineSwitches) {
    if (std::strcmp(f.info.name, name) != 0) continue;
    f.off(config);
    return true;
  }
  const int i = find_step(config->steps, name);
  if (i < 0 || !ablatable(config->steps[static_cast<std::size_t>(i)])) return false;
  return set_step(config, name, false);
}

}  // namespace hybridloc::algo
