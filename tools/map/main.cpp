// hybridloc-map: see map_tool.h and docs/map-image.md.
#include <cstdio>

#include "map_tool.h"

int main(int argc, char** argv) {
  return hybridloc::tools::run_map_tool(argc, argv, stdout, stderr);
}
