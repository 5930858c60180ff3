// Command-line parsing for hybridloc-vision (vision.cpp): positional arguments, `--name value`
// options and `--flag` switches, each command declaring what it accepts; strict number parsing.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace hybridloc::vision {

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // without the leading "--"
  std::set<std::string> flags;

  bool has(const std::string& name) const { return options.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const {
    const auto it = options.find(name);
    return it == options.end() ? fallback : it->second;
  }
};

// False with *error for an unknown option, a missing value or a repeated option.
bool parse_args(const std::vector<std::string>& args, const std::set<std::string>& value_options,
                const std::set<std::string>& flag_options, ParsedArgs* out, std::string* error);

// A finite number in [lo, hi]; false with *error naming the option.
bool parse_number(const std::string& name, const std::string& text, double lo, double hi, double* out,
                  std::string* error);

}  // namespace hybridloc::vision
