// The default variant's changes to the paper's localizer that can be switched off one by one, by
// name (`hybridloc-sim experiments --fine-ablate NAME`, repeatable), so that each is measured
// against the default without it (docs/fine_pose.md, the ablation table).
#pragma once

#include <cstddef>

#include "hybridloc/algo/localizer.h"

namespace hybridloc::algo {

struct AblationInfo {
  const char* name;
  const char* what;  // what switching it off leaves, one line
};

// Every name, in a fixed order.
inline constexpr AblationInfo kAblations[] = {
    {"object_evidence", "the laser alone picks among the candidate nodes"},
    {"object_choice", "the filter's place stands where unique objects put the robot at a look-alike one"},
    {"seed_handoff", "only the recognized nodes are seeded, not the node whose area holds a coarse pose"},
    {"one_place", "samples must gather in one node to converge, even at one place of the map"},
    {"look_alike", "a converged answer is localized even where another place's layout fits as well"},
    {"twins", "a converged answer is localized even when every recognized object has a twin elsewhere"},
    {"conflict", "a converged answer is localized even when unique objects put the robot elsewhere"},
    {"object_pose", "a converged answer is localized even when a recognized object puts the robot elsewhere"},
    {"region_handoff", "the node is where the samples converged, not the node whose area holds the pose"},
    {"local_search", "a converged pose that explains little of the scan stands, without a look around it"},
    {"laser_guess", "no place is named when no object is recognized, instead of the laser's guess"},
    {"unseen", "a converged answer is localized even where no node's layout has seen the robot's position"},
};
inline constexpr std::size_t kAblationCount = sizeof(kAblations) / sizeof(kAblations[0]);

// Switches the named change off in *config; false for an unknown name (config untouched).
bool ablate(const char* name, LocalizerConfig* config);

}  // namespace hybridloc::algo
