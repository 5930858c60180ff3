// What the robot senses at one place: scene features in the robot frame {R}
// (from the 8 pan directions) and the merged 360° laser scan in {R}.
#pragma once

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/features.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/static_vector.h"

namespace hybridloc::algo {

struct Observation {
  StaticVector<Feature, kMaxSceneFeatures> features;  // positions in {R}, mm
  StaticVector<Point2, kMaxScanPoints> scan_mm;       // points in {R}, mm
};

}  // namespace hybridloc::algo
