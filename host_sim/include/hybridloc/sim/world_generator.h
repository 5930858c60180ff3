// Random floor plans with look-alike rooms (`hybridloc-sim generate`, docs/world-generator.md): an
// apartment or an office in the world format, deterministic from a seed. Host code.
#pragma once

#include <cstdint>
#include <string>

#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

enum class WorldKind : std::uint8_t {
  kApartment,  // corridor, living room, kitchen, 2-3 look-alike bedrooms, maybe a bath: 5-7 rooms
  kOffice,     // corridor, 4-8 look-alike offices, a meeting room and a kitchen: 7-11 rooms
};
const char* world_kind_name(WorldKind kind);                      // "apartment", "office"
bool parse_world_kind(const std::string& name, WorldKind* kind);  // false for anything else

struct GeneratorOptions {
  WorldKind kind = WorldKind::kApartment;
  std::uint64_t seed = 1;
  int people = 2;  // `person` records, standing in the largest room, clear of doors and nodes
};

// Builds the world. Same options: the same world (and the same bytes from format_world). Returns
// false with *error when the result would not pass the world reader (it should always pass).
bool generate_world(const GeneratorOptions& options, World* out, std::string* error);

}  // namespace hybridloc::sim
