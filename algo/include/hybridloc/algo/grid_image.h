// Precomputed grid images of every node's spatial layout scan, used by the
// fine-pose particle filter (eq. 8: overlap of binary grid images).
#pragma once

#include <cstdint>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

// Owned by Map; built by Map::finalize() for every node.
class NodeGrids {
 public:
  void clear();
  // Rasterizes node `node`'s layout scan (node frame, mm). Nodes are built in order 0, 1, ...
  Status build(std::uint16_t node, Span<const Point2> scan_mm);
};

}  // namespace hybridloc::algo
