// `hybridloc-sim walk`: the mapper's walk through a world as the firmware service's JSON-lines requests
// (walk_command.cpp; walk_requests.h; docs/programs.md).
#pragma once

namespace hybridloc::sim {

// argv: the options after "walk". Exit code: 0 written, 2 usage, 1 world, walk or file errors.
int run_walk(int argc, char** argv);

}  // namespace hybridloc::sim
