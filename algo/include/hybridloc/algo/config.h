// Capacities of the localizer: every fixed buffer in algo is sized here.
// Overflow of any of them is an error value plus a counter, never silent.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hybridloc::algo {

// PCA-SIFT descriptor length (Ke & Sukthankar use 36 components).
inline constexpr std::size_t kDescriptorDim = 36;

// Map.
inline constexpr std::size_t kMaxNodes = 16;
inline constexpr std::size_t kMaxObjects = 192;           // object entries over all nodes
inline constexpr std::size_t kMaxObjectsPerNode = 32;
inline constexpr std::size_t kMaxFeaturesPerObject = 256;
inline constexpr std::size_t kMaxMapFeatures = 16384;     // features over all nodes
inline constexpr std::size_t kMaxEdges = 64;
inline constexpr std::size_t kLabelCapacity = 16;         // bytes, including the terminating zero

// One localization request.
inline constexpr std::size_t kMaxSceneFeatures = 2048;
inline constexpr std::size_t kMaxScanPoints = 1440;       // merged 360° scan (2 x 361 at 0.5° fits twice)

// Recognition: candidate correspondences of one node entering spectral matching.
inline constexpr std::size_t kMaxCorrespondences = 512;

// Fine pose: samples of the SIR filter.
inline constexpr std::size_t kMaxParticles = 1024;

static_assert(kMaxObjectsPerNode <= kMaxObjects, "a node cannot hold more objects than the map");
static_assert(kMaxFeaturesPerObject <= kMaxMapFeatures, "an object cannot hold more features than the map");
static_assert(kMaxNodes <= 255, "node indices are stored in 8 bits in particles");
static_assert(kMaxSceneFeatures <= 65535 && kMaxMapFeatures <= 65535, "feature indices are 16-bit");

}  // namespace hybridloc::algo
