// Visual features: a PCA-SIFT descriptor with the 3D position of its keypoint.
#pragma once

#include <cstring>

#include "hybridloc/algo/config.h"
#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/status.h"

namespace hybridloc::algo {

struct Descriptor {
  float v[kDescriptorDim] = {};
};

// A feature's position is in the frame of whoever holds it: {N} for a map
// feature, {R} for a scene feature.
struct Feature {
  Descriptor descriptor;
  Point3 position_mm;
};

// A short zero-terminated label ("A", "chair-2").
struct Label {
  char text[kLabelCapacity] = {};

  static Status make(const char* s, Label* out) {
    if (s == nullptr || out == nullptr || s[0] == '\0') return Status::kInvalidArgument;
    const std::size_t n = std::strlen(s);
    if (n >= kLabelCapacity) return Status::kCapacityExceeded;
    *out = Label();
    std::memcpy(out->text, s, n);
    return Status::kOk;
  }
  bool operator==(const Label& o) const { return std::strncmp(text, o.text, kLabelCapacity) == 0; }
  bool operator!=(const Label& o) const { return !(*this == o); }
};

inline float squared_distance(const Descriptor& a, const Descriptor& b) {
  float s = 0.0f;
  for (std::size_t i = 0; i < kDescriptorDim; ++i) {
    const float d = a.v[i] - b.v[i];
    s += d * d;
  }
  return s;
}

}  // namespace hybridloc::algo
