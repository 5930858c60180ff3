// hybridloc-ptu, the whole tool behind one entry point (main.cpp is a thin wrapper).
//   hybridloc-ptu [--bus IFACE | --sim] [--trace FILE] COMMAND [COMMAND ...]
//   COMMAND: enable | disable | goto PAN_DEG TILT_DEG | home | status | trace SECONDS
// Exit codes: see PtuExit and docs/pan-tilt.md.
#pragma once

#include <cstdio>

namespace hybridloc::tools {

enum PtuExit : int {
  kPtuOk = 0,
  kPtuUsage = 1,        // bad command line
  kPtuNoInterface = 2,  // the CAN interface is missing or the bus failed
  kPtuNoAnswer = 3,     // a node does not answer (no boot-up, SDO timeout, heartbeat lost)
  kPtuFault = 4,        // a drive fault, an SDO abort (decoded), a failed move
  kPtuRefused = 5,      // a target outside the limits
  kPtuOutput = 6,       // the trace or the standard output could not be written (frames or lines lost)
};

int run_ptu(int argc, char** argv, std::FILE* out, std::FILE* err);

}  // namespace hybridloc::tools
