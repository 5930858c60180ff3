// `hybridloc-sim record`: the mapper's walk through a world, written as a recording file
// (record_command.cpp; docs/recording-format.md).
#pragma once

namespace hybridloc::sim {

// argv: the options after "record". Exit code: 0 written, 2 usage, 1 world, camera, walk or file errors.
int run_record(int argc, char** argv);

}  // namespace hybridloc::sim
