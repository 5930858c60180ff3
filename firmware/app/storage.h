// Every byte the firmware program keeps, declared in one place (storage.cpp) and printed at start-up
// (`hybridloc-fw` writes the footprint to stderr; the README lists it). The boards keep their device
// objects in their own files' static storage and report their size through Board::footprint_bytes.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/firmware/json_request.h"
#include "hybridloc/firmware/recorder.h"
#include "hybridloc/firmware/service.h"
#include "hybridloc/hal/stereo_calibration.h"
#include "record_file.h"
#include "socket_server.h"

namespace hybridloc::firmware {

// The largest map image the program loads (a map at this build's capacities is about 3 MB).
inline constexpr std::size_t kMaxMapImageBytes = std::size_t{8} * 1024 * 1024;
// A request line, its newline and the bytes of the next one that came in the same read.
inline constexpr std::size_t kLineBufferBytes = 2 * (kRequestMaxBytes + 2);

// The PCA-SIFT eigenspace file (450,624 bytes for 36 x 3042 floats, a mean and a header).
inline constexpr std::size_t kMaxEigenspaceBytes = 512 * 1024;

// Record mode: the file's write buffer (records stream through it; larger ones go through whole), and
// the encode buffer of one message (the largest: an eye's image, or a view's features).
inline constexpr std::size_t kRecordFileBufferBytes = 64 * 1024;
inline constexpr std::size_t kRecordMessageBytes = record_message_max_bytes(kEyeMaxWidthPx * kEyeMaxHeightPx);

struct FirmwareStorage {
  LocalizationService service;
  std::uint8_t map_image[kMaxMapImageBytes];
  std::uint8_t eigenspace[kMaxEigenspaceBytes];
  char calibration[hal::kCalibMaxFileBytes];
  char line[kLineBufferBytes];
  char answer[kAnswerMaxBytes];
  SocketServer server;  // --socket: kMaxClients client slots, each with its own line buffer
  std::uint8_t record_buffer[kRecordFileBufferBytes];
  std::uint8_t record_message[kRecordMessageBytes];
  DirRecordFile record_file{Span<std::uint8_t>(record_buffer, kRecordFileBufferBytes)};
};

FirmwareStorage& storage();

}  // namespace hybridloc::firmware
