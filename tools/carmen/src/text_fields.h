// Splitting a text line into fields and reading numbers from them, strictly:
// the whole field must be a finite number. Private to hybridloc_carmen.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hybridloc::carmen::detail {

// Whitespace-separated fields of `line` (spaces, tabs, a trailing CR).
void split_fields(std::string_view line, std::vector<std::string_view>* fields);

// True when the whole field is a finite decimal number.
bool parse_double(std::string_view field, double* out);
// True when the whole field is a decimal integer in [0, max].
bool parse_count(std::string_view field, std::size_t max, std::size_t* out);

// printf into a std::string.
std::string strprintf(const char* format, ...) __attribute__((format(printf, 1, 2)));

// Reads a whole file into `out`; a name ending in ".gz" is gunzipped (needs zlib).
// False with a message in `error` when the file cannot be read.
bool read_text_file(const std::string& path, std::string* out, std::string* error);

}  // namespace hybridloc::carmen::detail
