// Heap allocations after boot, counted in the firmware program itself: app/allocation_counter.cpp
// interposes malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (operator new goes
// through malloc). What is counted: every allocation made on the service's thread after
// allocation_counter_arm(), outside an AllocationCounterPause. The simulated devices of the sim board
// (host_sim code, which may use the heap) run inside pauses or on their own threads; the robot has
// no such code.
#pragma once

#include <cstdint>

namespace hybridloc::firmware {

// Starts counting, on the calling thread, from now.
void allocation_counter_arm();
// Allocations counted since allocation_counter_arm().
std::uint64_t allocations_after_boot();

// While alive on a thread, that thread's allocations are not counted (simulated devices only).
class AllocationCounterPause {
 public:
  AllocationCounterPause();
  ~AllocationCounterPause();
  AllocationCounterPause(const AllocationCounterPause&) = delete;
  AllocationCounterPause& operator=(const AllocationCounterPause&) = delete;
};

}  // namespace hybridloc::firmware
