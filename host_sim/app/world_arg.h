// The arguments the world commands of hybridloc-sim share (record, walk, label-truth): the world they
// work on (`--world FILE` or `--builtin home`) and the mapper's `--seed N`.
#pragma once

#include <cstdint>
#include <string>

#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// Exactly one of world_path and builtin non-empty. False with *error ("needs one of --world FILE or
// --builtin home", "unknown built-in world 'x' (there is: home)", or the world file's error).
bool load_world_arg(const std::string& world_path, const std::string& builtin, World* out,
                    std::string* error);

// `--seed N`: digits only, at most 18 of them. False (and *out unchanged) otherwise.
bool parse_seed(const std::string& text, std::uint64_t* out);

}  // namespace hybridloc::sim
