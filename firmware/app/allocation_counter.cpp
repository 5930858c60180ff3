// Interposed allocation functions of the firmware program (glibc: the real ones are __libc_*).
// Linked only into the hybridloc-fw executable; tests and tools keep the C library's own.
#include "hybridloc/firmware/allocation_counter.h"

#include <malloc.h>
#include <stdlib.h>

#include <atomic>
#include <cerrno>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace hybridloc::firmware {
namespace {

std::atomic<std::uint64_t> g_count{0};
thread_local bool t_counted_thread = false;  // the service's thread, once armed
thread_local int t_pause_depth = 0;

inline void note() {
  if (t_counted_thread && t_pause_depth == 0) g_count.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

void allocation_counter_arm() {
  g_count.store(0);
  t_counted_thread = true;
}

std::uint64_t allocations_after_boot() {
  return g_count.load();
}

AllocationCounterPause::AllocationCounterPause() {
  ++t_pause_depth;
}

AllocationCounterPause::~AllocationCounterPause() {
  --t_pause_depth;
}

}  // namespace hybridloc::firmware

using hybridloc::firmware::note;

extern "C" {

void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}

void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}

void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}

void* memalign(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note();
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

}  // extern "C"
