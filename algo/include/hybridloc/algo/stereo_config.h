// Capacities of stereo depth (algo/src/stereo_depth.cpp): every bound of the matcher's fixed
// buffers and of what one call accepts. Read by stereo_depth.h and its callers (the vision tool,
// the localization service when it builds scene features).
#pragma once

#include <cstddef>
#include <cstdint>

namespace hybridloc::algo {

// Largest rectified eye accepted, in pixels a side (a bigger image is refused with
// kCapacityExceeded). 4096 covers the aloe pair (1282 x 1110) and every UVC stereo head we use.
inline constexpr std::uint32_t kStereoMaxImageSidePx = 4096;
// Largest disparity searched; the cost curve of one keypoint holds kStereoMaxDisparityPx + 1 scores.
inline constexpr std::int32_t kStereoMaxDisparityPx = 512;
// Largest half-width of the square correlation window (window side 2 r + 1).
inline constexpr std::int32_t kStereoMaxWindowRadiusPx = 10;
// Keypoints one call accepts (bounds the time of one call; SIFT on aloe gives about 10 000).
inline constexpr std::size_t kStereoMaxKeypoints = 32768;

static_assert(kStereoMaxWindowRadiusPx >= 1, "a correlation window needs neighbours");
// Window sums are 32-bit: side^2 * 255^2 must fit (sum of products, sum of squares).
static_assert((2 * kStereoMaxWindowRadiusPx + 1) * (2 * kStereoMaxWindowRadiusPx + 1) * 255 * 255 <
                  0x7fffffff,
              "window sums overflow 32 bits");
static_assert(kStereoMaxDisparityPx > 0 &&
                  kStereoMaxDisparityPx < static_cast<std::int32_t>(kStereoMaxImageSidePx),
              "the disparity range must fit inside an image row");
static_assert(kStereoMaxImageSidePx <= 65535, "pixel coordinates stay exact in float");

}  // namespace hybridloc::algo
