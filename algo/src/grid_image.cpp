// placeholder until the fine-pose work lands
#include "hybridloc/algo/grid_image.h"
namespace hybridloc::algo {
void NodeGrids::clear() {}
Status NodeGrids::build(std::uint16_t, Span<const Point2>) { return Status::kOk; }
}  // namespace hybridloc::algo
