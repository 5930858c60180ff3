// `hybridloc-sim generate`: a random apartment or office as a world file (generate_command.cpp).
#pragma once

namespace hybridloc::sim {

// argv: the options after "generate". Exit code: 0 written, 2 usage, 1 generation or file errors.
int run_generate(int argc, char** argv);

}  // namespace hybridloc::sim
