// The built-in home's map image for the firmware end-to-end tests: built once per test run for the camera
// the sim board will use (host_sim's mapper, build_map) and written into a temporary file that the
// firmware program loads with --map. Shared by the firmware's end-to-end and replay tests.
#pragma once

#include <string>

namespace hybridloc::test {

enum class HomeMapCamera { kRendered, kFeatures };

// The file's path (the same path for every call with the same camera in one run).
std::string home_map_file(HomeMapCamera camera);

}  // namespace hybridloc::test
