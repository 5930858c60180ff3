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
inline constexpr std::size_t kMaxObjects = 192;  // object entries over all nodes
inline constexpr std::size_t kMaxObjectsPerNode = 32;
inline constexpr std::size_t kMaxFeaturesPerObject = 256;
inline constexpr std::size_t kMaxMapFeatures = 16384;  // features over all nodes
inline constexpr std::size_t kMaxEdges = 64;
inline constexpr std::size_t kLabelCapacity = 16;      // bytes, including the terminating zero
inline constexpr std::size_t kMaxRegionVertices = 64;  // polygon of the area a node stands for

// One localization request.
inline constexpr std::size_t kMaxSceneFeatures = 2048;
inline constexpr std::size_t kMaxScanPoints = 1440;  // merged 360° scan (2 x 361 at 0.5° fits twice)

// Recognition: candidate correspondences of one node entering spectral matching.
inline constexpr std::size_t kMaxCorrespondences = 512;

// Fine pose: samples of the SIR filter.
inline constexpr std::size_t kMaxParticles = 1024;

// ---- Fine pose: grid images and SIR filter (section owned by the fine-pose stage) ----
// Binary grid image of eq. 8-9: a cell is occupied when a layout point falls in it. 100 mm measured
// better than 50 mm for the paper variant (docs/fine_pose.md).
inline constexpr float kGridCellMm = 100.0f;
// Nearest-layout-point field on the same cells (kDefault weights and refinement): each cell holds the
// index of the layout point nearest to its centre, "none" beyond kFieldRadiusMm; the distance itself is
// computed exactly from that point.
inline constexpr float kFieldRadiusMm = 1000.0f;
// Layout points farther than this from the node are ignored (and counted).
inline constexpr float kGridMaxRangeMm = 12000.0f;
// Empty border around the layout's bounding box.
inline constexpr float kGridMarginMm = 500.0f;
// Pool of grid cells over all nodes: kMaxNodes home-scale nodes whose layout fits an 18 m x 18 m box
// (an 8 m-radius scan, margins and some slack). A bigger node (a 12 m lab scan) takes a larger share.
inline constexpr std::size_t kGridHomeNodeSideCells = 180;
inline constexpr std::size_t kGridPoolCells = kMaxNodes * kGridHomeNodeSideCells * kGridHomeNodeSideCells;
// Cells are allocated per node in 64-cell words (one bit each in the binary image).
inline constexpr std::size_t kGridPoolWords = kGridPoolCells / 64 + kMaxNodes;
// Layout points kept over all nodes (each node also keeps one far sentinel point).
inline constexpr std::size_t kGridPointPool = kMaxNodes * (kMaxScanPoints + 1);
// Fine-pose filter.
inline constexpr std::size_t kMaxFineSeeds = kMaxNodes;  // candidate seeds per estimate() call
inline constexpr std::size_t kMaxFilterPoints = 120;     // kDefault: robot points used inside the filter
inline constexpr std::size_t kMaxRefineIterations = 30;  // kDefault: Gauss-Newton steps at the end
// Largest FinePoseConfig::max_iterations accepted (the default is 60): a bound on the time of one estimate.
inline constexpr std::size_t kMaxFineIterations = 1000;

static_assert(kMaxScanPoints < 65535, "layout point indices are 16-bit in the field");
static_assert(kMaxFilterPoints <= kMaxScanPoints, "the filter subsample is part of the scan");
// ---- end of fine-pose section ----

static_assert(kMaxObjectsPerNode <= kMaxObjects, "a node cannot hold more objects than the map");
static_assert(kMaxFeaturesPerObject <= kMaxMapFeatures, "an object cannot hold more features than the map");
static_assert(kMaxNodes <= 255, "node indices are stored in 8 bits in particles");
static_assert(kMaxSceneFeatures <= 65535 && kMaxMapFeatures <= 65535, "feature indices are 16-bit");

}  // namespace hybridloc::algo
