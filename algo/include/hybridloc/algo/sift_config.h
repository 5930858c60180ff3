// Capacities and fixed sizes of SIFT feature extraction (sift.h, pca_sift.h). Every buffer of the
// extractor is sized from these; the firmware instantiates SiftBuffers<kCameraMaxWidthPx,
// kCameraMaxHeightPx, kCameraMaxKeypoints> in static storage, host tools instantiate larger ones.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/config.h"

namespace hybridloc::algo {

// The robot's camera: one eye of the stereo pair, after rectification.
inline constexpr std::size_t kCameraMaxWidthPx = 640;
inline constexpr std::size_t kCameraMaxHeightPx = 480;
// Keypoints kept per image (the strongest by |DoG| response; the rest are dropped and counted).
inline constexpr std::size_t kCameraMaxKeypoints = 2048;

// Scale space: scales per octave S accepted by SiftParams (Lowe uses 3), octaves at most.
inline constexpr std::uint32_t kSiftMinScalesPerOctave = 2;
inline constexpr std::uint32_t kSiftMaxScalesPerOctave = 3;
inline constexpr std::uint32_t kSiftMaxOctaves = 12;
// Smallest octave side processed (an octave smaller than this is not built).
inline constexpr std::uint32_t kSiftMinOctaveSidePx = 16;
// Largest Gaussian kernel radius (taps each side) of the separable blur: 4 sigma of the largest
// blur increment of any accepted S and sigma0 (SiftParams::validate refuses the rest).
inline constexpr std::uint32_t kSiftMaxKernelRadiusPx = 32;
// Dominant orientations: histogram bins and orientations kept per extremum.
inline constexpr std::uint32_t kSiftOrientationBins = 36;
inline constexpr std::uint32_t kSiftMaxOrientationsPerPoint = 4;

// SIFT-128: 4 x 4 cells of 8 orientation bins.
inline constexpr std::size_t kSiftCells = 4;
inline constexpr std::size_t kSiftCellBins = 8;
inline constexpr std::size_t kSift128Dim = kSiftCells * kSiftCells * kSiftCellBins;

// PCA-SIFT (Ke & Sukthankar 2004): a kPcaPatchSidePx square patch sampled at the keypoint's scale
// and orientation; its horizontal and vertical gradients on the (side-2)^2 interior form the
// gradient vector, which is projected onto kDescriptorDim eigenvectors.
inline constexpr std::size_t kPcaPatchSidePx = 41;
inline constexpr std::size_t kPcaGradientSidePx = kPcaPatchSidePx - 2;
inline constexpr std::size_t kPcaGradientDim = 2 * kPcaGradientSidePx * kPcaGradientSidePx;  // 3042
inline constexpr std::size_t kPcaOutputDim = kDescriptorDim;                                 // 36
// Side of the PCA-SIFT patch in units of the keypoint's sigma (SIFT-128's 4 cells of 3 sigma span 12).
inline constexpr float kPcaPatchSupportSigmas = 16.0f;
// Gaussian weight of the gradients, sigma in units of the patch side (0.5: half the side, as SIFT-128).
inline constexpr float kPcaWindowSigmaPatches = 0.25f;

static_assert(kSift128Dim == 128, "SIFT-128 is 4 x 4 x 8");
static_assert(kPcaGradientDim == 3042, "Ke & Sukthankar's 41 x 41 patch gives 3042 gradients");
static_assert(kPcaOutputDim <= kPcaGradientDim, "a projection cannot add dimensions");
static_assert(kSiftMaxScalesPerOctave + 3 <= 8, "Gaussian levels per octave are counted in 8 bits");
static_assert(kCameraMaxWidthPx >= kSiftMinOctaveSidePx && kCameraMaxHeightPx >= kSiftMinOctaveSidePx,
              "the camera image must hold at least one octave");
static_assert(kCameraMaxKeypoints > 0 && kCameraMaxKeypoints <= 65535, "keypoint indices are 16-bit");

}  // namespace hybridloc::algo
