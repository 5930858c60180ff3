// Per-keypoint computations of SIFT on one Gaussian level (internal to algo; called by sift.cpp):
// dominant orientations, the SIFT-128 descriptor and the PCA-SIFT gradient vector. Positions and
// sigma are in the level's (octave's) pixels; angles in radians from +x towards +y.
#pragma once

#include <cstdint>

#include "hybridloc/algo/sift.h"
#include "sift_image_ops.h"

namespace hybridloc::algo::detail {

// atan2 in (-pi, pi], absolute error below 2e-4 rad (a minimax polynomial on [0, 1]).
float fast_atan2(float y, float x);

// Orientations of the gradient histogram peaks (36 bins, window 1.5 sigma, peaks >= 0.8 of the
// highest, parabolic interpolation). Returns how many were written to angles_rad (<= max_angles).
std::uint32_t dominant_orientations(const FloatImage& level, float x, float y, float sigma_px,
                                    float* angles_rad, std::uint32_t max_angles);

// Lowe's descriptor: 4 x 4 cells of 3 sigma, 8 bins, trilinear votes, Gaussian window of half the
// descriptor width, unit norm, components clamped at 0.2, unit norm again.
void sift128_descriptor(const FloatImage& level, float x, float y, float sigma_px, float angle_rad,
                        Sift128Descriptor* out);

// PCA-SIFT input: a kPcaPatchSidePx square patch of side kPcaPatchSupportSigmas * sigma, rotated
// by angle_rad, sampled bilinearly; its x and y gradients on the interior (x block then y block,
// row-major), normalised to unit length. `gradient` holds kPcaGradientDim floats.
void pca_gradient_vector(const FloatImage& level, float x, float y, float sigma_px, float angle_rad,
                         float* gradient);

}  // namespace hybridloc::algo::detail
