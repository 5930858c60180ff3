// The default variant's changes to the paper's localizer that can be switched off one by one, by
// name (`hybridloc-sim experiments --fine-ablate NAME`, repeatable), so that each is measured
// against the default without it (docs/fine_pose.md, the ablation table). The names are the fine
// pose's switches (below) and the rows of the post-filter table (post_filter.h) that are not always on.
#pragma once

#include <cstddef>

#include "hybridloc/algo/localizer.h"
#include "hybridloc/base/span.h"

namespace hybridloc::algo {

struct AblationInfo {
  const char* name;
  const char* what;  // what switching it off leaves, one line
};

// How many names there are for a table of post-filter steps (the built-in one by default), and the
// i-th: the fine pose's switches first, then the steps in table order.
std::size_t ablation_count(Span<const PostFilterStep> steps = Span<const PostFilterStep>(kPostFilterSteps));
AblationInfo ablation_at(std::size_t i,
                         Span<const PostFilterStep> steps = Span<const PostFilterStep>(kPostFilterSteps));

// Switches the named change off in *config (a post-filter step of config->steps, or a fine pose
// switch); false for an unknown name (config untouched).
bool ablate(const char* name, LocalizerConfig* config);

}  // namespace hybridloc::algo
