#include "support/heap_guard.h"

#include <cstdio>

#include "hybridloc/algo/eigen.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

namespace {

std::size_t g_eigen_asserts = 0;

class CountingAllocator : public TestMemoryAllocator {
 public:
  CountingAllocator() = default;
  void set_inner(TestMemoryAllocator* inner) { inner_ = inner; }
  char* alloc_memory(size_t size, const char* file, size_t line) override {
    ++count_;
    return inner_->alloc_memory(size, file, line);
  }
  void free_memory(char* memory, size_t size, const char* file, size_t line) override {
    inner_->free_memory(memory, size, file, line);
  }
  const char* name() const override { return inner_->name(); }
  const char* alloc_name() const override { return inner_->alloc_name(); }
  const char* free_name() const override { return inner_->free_name(); }
  TestMemoryAllocator* actualAllocator() override { return inner_->actualAllocator(); }
  std::size_t count() const { return count_; }
  TestMemoryAllocator* inner() const { return inner_; }

 private:
  TestMemoryAllocator* inner_ = nullptr;
  std::size_t count_ = 0;
};

// Constructed before main() and never destroyed during the run: CppUTest's leak
// detector keeps a pointer to the allocator of every block it records, and a
// guard must not allocate anything itself.
CountingAllocator g_counting_allocator;
CountingAllocator* const g_counting = &g_counting_allocator;
std::size_t g_eigen_at_start = 0;
std::size_t g_count_at_start = 0;

}  // namespace

extern "C" void hybridloc_eigen_assert_failed(const char* expr, const char* file, int line);
extern "C" void hybridloc_eigen_assert_failed(const char* expr, const char* file, int line) {
  ++g_eigen_asserts;
  std::fprintf(stderr, "Eigen assertion failed: %s (%s:%d)\n", expr, file, line);
}

namespace hybridloc::test {

HeapGuard::HeapGuard() {
  g_counting->set_inner(getCurrentNewAllocator());
  g_count_at_start = g_counting->count();
  g_eigen_at_start = g_eigen_asserts;
  setCurrentNewAllocator(g_counting);
#if defined(HYBRIDLOC_EIGEN_CHECKS)
  Eigen::internal::set_is_malloc_allowed(false);
#endif
}

HeapGuard::~HeapGuard() {
  if (active_) stop();
}

std::size_t HeapGuard::stop() {
#if defined(HYBRIDLOC_EIGEN_CHECKS)
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  active_ = false;
  setCurrentNewAllocator(g_counting->inner());
  return (g_counting->count() - g_count_at_start) + (g_eigen_asserts - g_eigen_at_start);
}

std::size_t eigen_assert_count() {
  return g_eigen_asserts;
}
void reset_eigen_assert_count() {
  g_eigen_asserts = 0;
}

}  // namespace hybridloc::test
