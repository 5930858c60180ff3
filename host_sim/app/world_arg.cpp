// load_world_arg and parse_seed (world_arg.h).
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

bool parse_seed(const std::string& text, std::uint64_t* out) {
  if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  *out = std::stoull(text);
  return true;
}

}  // namespace hybridloc::sim
