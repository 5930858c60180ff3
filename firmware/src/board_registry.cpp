// The table of linked boards: a fixed array filled by the boards' static registrations.
#include "hybridloc/firmware/board_registry.h"

#include <cstring>

namespace hybridloc::firmware {
namespace {

struct Registry {
  BoardEntry entries[kMaxBoards];
  std::size_t count = 0;
};

// A function-local static: registrations from other files' static initializers find it built.
Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

BoardRegistration::BoardRegistration(const char* name, const char* summary, BoardFactory make) {
  Registry& r = registry();
  if (r.count < kMaxBoards) r.entries[r.count++] = BoardEntry{name, summary, make};
}

std::size_t board_count() {
  return registry().count;
}

const BoardEntry& board_entry(std::size_t i) {
  return registry().entries[i];
}

const BoardEntry* find_board(const char* name) {
  if (name == nullptr) return nullptr;
  Registry& r = registry();
  for (std::size_t i = 0; i < r.count; ++i) {
    if (std::strcmp(r.entries[i].name, name) == 0) return &r.entries[i];
  }
  return nullptr;
}

}  // namespace hybridloc::firmware
