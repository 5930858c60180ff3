// Default Eigen assertion hook for builds with HYBRIDLOC_EIGEN_CHECKS: report and
// abort (a failed Eigen assertion is a programmer error). Tests override it.
#include "hybridloc/algo/eigen.h"

#include <cstdio>
#include <cstdlib>

#if defined(HYBRIDLOC_EIGEN_CHECKS)
extern "C" __attribute__((weak)) void hybridloc_eigen_assert_failed(const char* expr, const char* file,
                                                                    int line) {
  std::fprintf(stderr, "Eigen assertion failed: %s (%s:%d)\n", expr, file, line);
  std::abort();
}
#endif
