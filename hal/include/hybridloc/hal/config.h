// Capacities and protocol limits of the hal codecs: every fixed buffer in hal is sized here.
// Overflow of any of them is an error value plus a counter, never silent.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hybridloc::hal {

// CAN 2.0 (classic) frames and the Linux `struct can_frame` record.
inline constexpr std::size_t kCanMaxDataBytes = 8;
inline constexpr std::size_t kCanRecordBytes = 16;        // sizeof(struct can_frame), CAN_MTU
inline constexpr std::size_t kCanIfaceNameCapacity = 16;  // bytes incl. the terminating zero (IFNAMSIZ)
// "(18446744073709.551615) " + 15-char interface + " " + 8-digit id + "#" + 16 hex digits + NUL, rounded up.
inline constexpr std::size_t kCandumpLineCapacity = 80;

// CANopen.
inline constexpr std::uint8_t kCanopenMaxNodeId = 127;
inline constexpr std::uint32_t kSdoDefaultTimeoutMs = 300;  // per attempt
inline constexpr std::uint8_t kSdoDefaultRetries = 1;       // attempts after the first one
inline constexpr std::size_t kPdoMaxFields = 8;             // eight 1-byte fields fill a frame

// CiA 402.
inline constexpr std::uint32_t kCia402DefaultStateTimeoutMs = 1000;  // bring-up: max time in one state
inline constexpr std::uint32_t kCia402FaultResetWaitMs = 200;        // after a reset edge, before another
inline constexpr std::uint8_t kCia402MaxFaultResets = 3;             // reset edges before giving up
inline constexpr std::uint32_t kCia402DefaultAckTimeoutMs = 200;     // PP: new set-point -> bit 12
inline constexpr std::uint32_t kCia402DefaultMoveTimeoutMs = 10000;  // PP: start -> target reached

// SICK LMS2xx telegrams: 0x02 | address | length (2) | command | data... | CRC (2).
inline constexpr std::size_t kLmsHeaderBytes = 4;  // STX, address, length LE
inline constexpr std::size_t kLmsCrcBytes = 2;
inline constexpr std::size_t kLmsMaxLengthField = 812;  // command + data + status
inline constexpr std::size_t kLmsMaxTelegramBytes = kLmsHeaderBytes + kLmsMaxLengthField + kLmsCrcBytes;
inline constexpr std::size_t kLmsMaxScanValues = 401;  // 100° at 0.25°

static_assert(kCanRecordBytes == 16, "struct can_frame is 16 bytes on Linux");
static_assert(kCandumpLineCapacity >=
                  1 + 20 + 1 + 6 + 2 + (kCanIfaceNameCapacity - 1) + 1 + 8 + 1 + 2 * 8 + 1,
              "a candump line with the longest fields must fit");
static_assert(kPdoMaxFields <= kCanMaxDataBytes, "a PDO field is at least one byte");
static_assert(kLmsMaxScanValues * 2 + 2 + 1 + 1 <= kLmsMaxLengthField,
              "a full scan reply must fit a telegram");

}  // namespace hybridloc::hal

// ---- Camera section (stereo camera: frames, V4L2 capture, rectification, recorded files) ----
namespace hybridloc::hal {

// One eye of the side-by-side stereo frame (the V4L2 frame is twice as wide).
inline constexpr std::size_t kCameraMaxEyeWidthPx = 1280;
inline constexpr std::size_t kCameraMaxEyeHeightPx = 720;
inline constexpr std::size_t kCameraMaxEyePixels = kCameraMaxEyeWidthPx * kCameraMaxEyeHeightPx;
inline constexpr std::size_t kV4l2MaxBuffers = 4;            // MMAP buffers requested (and the most accepted)
inline constexpr std::size_t kV4l2MinBuffers = 2;            // fewer granted by the driver is an error
inline constexpr std::uint32_t kCameraMaxTimeoutMs = 10000;  // longest wait of one capture()
inline constexpr std::uint32_t kCameraDefaultReopenIntervalMs = 500;  // between reopen attempts after unplug
inline constexpr std::size_t kCameraMaxDropsPerCapture = 2 * kV4l2MaxBuffers;  // short frames, then error
inline constexpr std::size_t kCameraPathCapacity = 256;     // bytes incl. the terminating zero
inline constexpr std::size_t kCameraMessageCapacity = 320;  // last error message incl. the zero
inline constexpr std::size_t kRecordedMaxFrames = 128;      // entries of a recorded-files frame list
inline constexpr std::size_t kPgmMaxHeaderBytes = 256;      // "P5 <w> <h> <maxval>" with comments
inline constexpr int kRectifyFracBits = 8;                  // fixed point of the rectification map: 1/256 px

static_assert(kCameraMaxEyeWidthPx % 2 == 0, "YUYV pairs pixels");
static_assert(kV4l2MinBuffers <= kV4l2MaxBuffers, "buffer bounds");
static_assert(kCameraMaxEyeWidthPx * 2 * 2 < (1u << 16), "a YUYV row fits 16 bits");
static_assert(kCameraMaxEyeWidthPx << kRectifyFracBits < (1u << 30), "fixed-point map fits int32");

}  // namespace hybridloc::hal
