// The one way algo includes Eigen. With HYBRIDLOC_EIGEN_CHECKS (test builds)
// Eigen's assertions, including the EIGEN_RUNTIME_NO_MALLOC check, call a hook
// that tests override to turn a forbidden allocation into a test failure
// instead of an abort.
#pragma once

#if defined(HYBRIDLOC_EIGEN_CHECKS)
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
extern "C" void hybridloc_eigen_assert_failed(const char* expr, const char* file, int line);
#define eigen_assert(x) ((x) ? static_cast<void>(0) : hybridloc_eigen_assert_failed(#x, __FILE__, __LINE__))
#endif

#include <Eigen/Core>
#include <Eigen/SVD>
