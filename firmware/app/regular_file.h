// The one reader of the firmware's input files: the map image, the robot configuration, the PCA-SIFT
// eigenspace and the stereo calibration. Each must be a regular file: a FIFO, a directory, a device
// or a socket is refused by name, without blocking (the file is opened O_NONBLOCK and looked at
// before a byte is read), and a file larger than its static buffer is refused with both sizes.
#pragma once

#include <cstddef>

namespace hybridloc::firmware {

// What kind of file `mode` (st_mode) is, for a refusal: "a directory", "a FIFO", ...
const char* file_kind_name(unsigned mode);

// Reads the whole file at `path` into dst[0 .. capacity). Returns the bytes read; on failure 0 and
// error (zero-terminated, at most error_cap bytes) says why, "WHAT PATH: reason" (error[0] == '\0' on
// success). `what` names the file in the message ("map file", "config", ...).
std::size_t read_regular_file(const char* what, const char* path, void* dst, std::size_t capacity,
                              char* error, std::size_t error_cap);

}  // namespace hybridloc::firmware
