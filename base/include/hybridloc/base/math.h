// Mathematical constants of the whole tree (algo, hal, firmware, host code and tests): one home each.
#pragma once

namespace hybridloc {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace hybridloc
