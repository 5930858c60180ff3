// The recording file: a mapping recording (recording.h) as line-oriented text, written by
// `hybridloc-sim record` and read by `hybridloc-map build --recording FILE`. Format, limits and
// messages: docs/recording-format.md.
//
// Every value reads back bit-exactly: parse_recording(format_recording(r)) == r for any recording that
// write_recording accepts (angles are degrees in the file and radians in memory, converted so that the
// radians come back exactly). Errors are values: nothing here throws or crashes on any input; the first
// problem is reported in *error (error may be null) and *out is left unchanged.
#pragma once

#include <cstddef>
#include <string>

#include "hybridloc/mapping/recording.h"

namespace hybridloc::mapping {

// The longest node name in a recording (RecordedNode::name), in bytes.
inline constexpr std::size_t kMaxRecordedNameBytes = 15;

// The text of a recording. Writes whatever it is given; only a recording write_recording accepts
// (finite values, names and labels that are single tokens, indices in range) parses back.
std::string format_recording(const Recording& r);

// Checks that r can be written and reads back the same, then writes format_recording(r) to path. On
// failure: "PATH: what is wrong" (for example "PATH: scan 3: point 12 is not finite").
bool write_recording(const std::string& path, const Recording& r, std::string* error);

// Reads the text of a recording. On failure: "line N: what is wrong" (N counts from 1, every line,
// comments and blank lines too).
bool parse_recording(const std::string& text, Recording* out, std::string* error);

// Reads a recording file. On failure: "PATH: cannot open: STRERROR" and the like, or
// "PATH: line N: what is wrong" for the text.
bool load_recording(const std::string& path, Recording* out, std::string* error);

}  // namespace hybridloc::mapping
