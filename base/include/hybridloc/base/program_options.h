// What every hybridloc program answers the same way: --help and -h (its usage on stdout, exit 0) and
// --version (the project version and the map image format it reads, on stdout, exit 0). Only for
// programs: HYBRIDLOC_VERSION is the CMake project version, given to every hybridloc-* executable by
// cmake/version.cmake (one home: project() in the top-level CMakeLists.txt). No heap, no exceptions.
#pragma once

#include <cstdio>
#include <cstring>

#ifndef HYBRIDLOC_VERSION
#error "HYBRIDLOC_VERSION is the project version, defined for the programs by cmake/version.cmake"
#endif

namespace hybridloc {

inline constexpr const char* kProjectVersion = HYBRIDLOC_VERSION;

enum class ProgramOption { kNone, kHelp, kVersion };

// The first --help, -h or --version among argv[first..argc) (none after a "--"), wherever it stands: a
// subcommand's `--help` is answered as the program's.
inline ProgramOption find_program_option(int argc, const char* const* argv, int first = 1) {
  for (int i = first; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0) break;
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) return ProgramOption::kHelp;
    if (std::strcmp(argv[i], "--version") == 0) return ProgramOption::kVersion;
  }
  return ProgramOption::kNone;
}

// "hybridloc-map 0.1.0 (map image format 1)": the caller passes algo::kMapImageFormatVersion.
inline void print_version(std::FILE* out, const char* program, unsigned map_image_format_version) {
  std::fprintf(out, "%s %s (map image format %u)\n", program, kProjectVersion, map_image_format_version);
}

}  // namespace hybridloc
