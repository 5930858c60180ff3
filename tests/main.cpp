// The one CppUTest runner for every suite in this binary, with the skip count of support/skip.h.
#include <cstdio>

#include "support/skip.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/TestPlugin.h>
#include <CppUTest/TestRegistry.h>

namespace {

// Counts the tests that ran, to tell a run of nothing but skips (exit kSkipExitCode) from a passing one.
class RanCounter : public TestPlugin {
 public:
  RanCounter() : TestPlugin("hybridloc-ran-counter") {}
  void postTestAction(UtestShell&, TestResult&) override { ++ran_; }
  int ran() const { return ran_; }

 private:
  int ran_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  RanCounter counter;
  TestRegistry::getCurrentRegistry()->installPlugin(&counter);
  const int failures = CommandLineTestRunner::RunAllTests(argc, argv);
  TestRegistry::getCurrentRegistry()->removePluginByName("hybridloc-ran-counter");
  const int skipped = hybridloc::test::skipped_count();
  if (skipped > 0) {
    // After CppUTest's totals, which count a skipped test as ran (.ci/run subtracts these).
    std::printf("hybridloc-tests: %d skipped\n", skipped);
  }
  if (failures != 0) return 1;  // never kSkipExitCode by accident (77 failures)
  if (counter.ran() > 0 && skipped == counter.ran()) return hybridloc::test::kSkipExitCode;
  return 0;
}
