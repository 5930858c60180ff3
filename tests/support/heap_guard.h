// Proves that a block of code allocates nothing: counts every operator new
// (through CppUTest's allocator hook) and forbids Eigen's runtime malloc
// (EIGEN_RUNTIME_NO_MALLOC, routed to a test failure by the Eigen hook).
#pragma once

#include <cstddef>

namespace hybridloc::test {

class HeapGuard {
 public:
  HeapGuard();   // starts counting
  ~HeapGuard();  // stops counting if stop() was not called
  // Stops counting and returns the number of allocations seen (new + Eigen).
  std::size_t stop();

 private:
  bool active_ = true;
};

// Number of Eigen assertions (including forbidden mallocs) since the last reset.
std::size_t eigen_assert_count();
void reset_eigen_assert_count();

}  // namespace hybridloc::test
