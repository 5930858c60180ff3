// The skip record of support/skip.h.
#include "support/skip.h"

#include <cstdio>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace hybridloc::test {
namespace {

int g_skipped = 0;

}  // namespace

void mark_skipped(const char* reason) {
  ++g_skipped;
  const UtestShell* current = UtestShell::getCurrent();
  std::printf("\nSKIPPED: %s.%s: %s\n", current->getGroup().asCharString(), current->getName().asCharString(),
              reason);
  std::fflush(stdout);
}

int skipped_count() {
  return g_skipped;
}

}  // namespace hybridloc::test
