// Command-line parsing for hybridloc-vision (cli_args.h).
#include "cli_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace hybridloc::vision {

bool parse_args(const std::vector<std::string>& args, const std::set<std::string>& value_options,
                const std::set<std::string>& flag_options, ParsedArgs* out, std::string* error) {
  *out = ParsedArgs();
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      const std::string name = a.substr(2);
      if (flag_options.count(name) > 0) {
        out->flags.insert(name);
      } else if (value_options.count(name) > 0) {
        if (i + 1 >= args.size()) {
          *error = "option --" + name + " needs a value";
          return false;
        }
        if (out->options.count(name) > 0) {
          *error = "option --" + name + " given twice";
          return false;
        }
        out->options[name] = args[++i];
      } else {
        *error = "unknown option --" + name;
        return false;
      }
    } else {
      out->positional.push_back(a);
    }
  }
  return true;
}

bool parse_number(const std::string& name, const std::string& text, double lo, double hi, double* out,
                  std::string* error) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < lo ||
      v > hi) {
    *error = "--" + name + " must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
             "], not '" + text + "'";
    return false;
  }
  *out = v;
  return true;
}

}  // namespace hybridloc::vision
