// The simulated pan/tilt mount's wiring, one for the sim board (sim_board.cpp) and for
// `hybridloc-ptu --sim` (tools/ptu): two simulated CiA 402 drives, pan node 5 and tilt node 6, behind
// an AF_UNIX socketpair that carries SocketCAN records; the master's SocketCanBus adopts the other
// end. Host code (the simulated drives use the heap).
#pragma once

#include <cstdint>
#include <memory>

#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/sim/sim_cia402_drive.h"

namespace hybridloc::firmware {

inline constexpr std::uint8_t kSimPanNode = 5;
inline constexpr std::uint8_t kSimTiltNode = 6;

enum class SimPanTiltError : std::uint8_t { kNone, kSocketpair, kAdopt };

// The drives, powered on at `now_us` (their clock), with `bus` adopting the master's end. nullptr
// when the socketpair cannot be made (*error kSocketpair) or `bus` refuses its end (kAdopt; the
// bus's last_message() says why).
std::unique_ptr<sim::SimCanBus> wire_sim_pan_tilt(hal::SocketCanBus& bus, std::uint64_t now_us,
                                                  SimPanTiltError* error);

}  // namespace hybridloc::firmware
