// The boards a firmware program was linked with. Each board file registers itself with a static
// BoardRegistration; `--board NAME` picks one of those that are linked. A robot-only build links only
// the robot board and `--board sim` then says so. No #ifdef anywhere: what is linked decides.
#pragma once

#include <cstddef>

#include "hybridloc/firmware/board.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kMaxBoards = 8;

// What the command line passes to a board (any may be null).
struct BoardOptions {
  const char* config_path = nullptr;  // --config: the robot's device and mounting file
  const char* sim_world = nullptr;    // --sim-world: a world file, or "home"
  const char* sim_camera = nullptr;   // --sim-camera: rendered (default) or features
  const char* recording = nullptr;    // --recording: the MCAP file the replay board replays
};

// Makes (once) and returns the board, in the board file's static storage; nullptr with *error set
// when the options are unusable.
using BoardFactory = Board* (*)(const BoardOptions& options, const char** error);

struct BoardEntry {
  const char* name = nullptr;
  const char* summary = nullptr;
  BoardFactory make = nullptr;
};

class BoardRegistration {
 public:
  BoardRegistration(const char* name, const char* summary, BoardFactory make);
};

// The registered boards, in registration order.
std::size_t board_count();
const BoardEntry& board_entry(std::size_t i);
// nullptr when no board of that name is linked.
const BoardEntry* find_board(const char* name);

}  // namespace hybridloc::firmware
