// load_world_arg (world_arg.h).
#include "world_arg.h"

namespace hybridloc::sim {

bool load_world_arg(const std::string& world_path, const std::string& builtin, World* out,
                    std::string* error) {
  if (world_path.empty() == builtin.empty()) {
    *error = "needs one of --world FILE or --builtin home";
    return false;
  }
  if (!builtin.empty()) {
    if (builtin != "home") {
      *error = "unknown built-in world '" + builtin + "' (there is: home)";
      return false;
    }
    *out = builtin_home();
    return true;
  }
  return load_world(world_path, out, error);
}

}  // namespace hybridloc::sim
