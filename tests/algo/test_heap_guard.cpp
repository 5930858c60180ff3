// The zero-heap tests are only worth something if the guard sees allocations.
#include "hybridloc/algo/eigen.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

TEST_GROUP(HeapGuard){};

TEST(HeapGuard, CountsOperatorNew) {
  hybridloc::test::HeapGuard guard;
  int* p = new int(3);
  const std::size_t n = guard.stop();
  delete p;
  LONGS_EQUAL(1, n);
}

TEST(HeapGuard, CountsNothingWhenNothingIsAllocated) {
  hybridloc::test::HeapGuard guard;
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity() * 2.0;
  const std::size_t n = guard.stop();
  DOUBLES_EQUAL(2.0, m(1, 1), 0.0);
  LONGS_EQUAL(0, n);
}

#if defined(HYBRIDLOC_EIGEN_CHECKS)
TEST(HeapGuard, CountsADynamicEigenMatrix) {
  hybridloc::test::HeapGuard guard;
  {
    Eigen::MatrixXd m(4, 4);
    m.setZero();
  }
  const std::size_t n = guard.stop();
  CHECK(n >= 1);
}
#endif
