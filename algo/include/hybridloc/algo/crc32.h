// CRC-32 (IEEE) for the map image: the one in base (base/crc32.h).
#pragma once

#include "hybridloc/base/crc32.h"

namespace hybridloc::algo {

using ::hybridloc::crc32_ieee;
using ::hybridloc::crc32_ieee_update;

}  // namespace hybridloc::algo
