// hybridloc-map: see map_tool.h and docs/map-image.md.
#include <cstdio>
#include <exception>

#include "map_tool.h"

int main(int argc, char** argv) {
  // No exception leaves main (an uncaught one aborts with 134): what escapes the tool is a file error.
  try {
    return hybridloc::tools::run_map_tool(argc, argv, stdout, stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hybridloc-map: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "hybridloc-map: an unexpected error\n");
  }
  return hybridloc::tools::kMapFileError;
}
