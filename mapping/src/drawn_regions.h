// Do two regions the mapper drew (map frame, millimetres) touch: share more than min_shared_mm of
// boundary, or overlap (crossing edges, or one inside the other)? The map builder joins such nodes by
// an arc (recording_map.h). Private to the mapping layer; used by recording_map.cpp.
#pragma once

#include <vector>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::mapping::detail {

// False when either region has fewer than 3 vertices. Computed in double precision.
bool drawn_regions_touch(const std::vector<algo::Point2>& a, const std::vector<algo::Point2>& b,
                         double min_shared_mm);

}  // namespace hybridloc::mapping::detail
