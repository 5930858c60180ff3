// The world a hybridloc-sim command works on: `--world FILE` or `--builtin home` (the commands that
// take either: record, walk, label-truth).
#pragma once

#include <string>

#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Exactly one of world_path and builtin non-empty. False with *error ("needs one of --world FILE or
// --builtin home", "unknown built-in world 'x' (there is: home)", or the world file's error).
bool load_world_arg(const std::string& world_path, const std::string& builtin, World* out,
                    std::string* error);

}  // namespace hybridloc::sim
