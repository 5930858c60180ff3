// `hybridloc-map label` where cpp-httplib was not found at configure time (scripts/deps.sh build).
#include "map_tool.h"

namespace hybridloc::tools {

int label_command(const std::vector<std::string>&, std::FILE*, std::FILE* err) {
  std::fprintf(err, "hybridloc-map label: not built in (cpp-httplib was not found: scripts/deps.sh build)\n");
  return kMapUsage;
}

}  // namespace hybridloc::tools
