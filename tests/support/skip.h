// Runtime skips for CppUTest 4.0, which has none: a test that cannot run on this machine (no
// /dev/video0, no vcan0) says so with HYBRIDLOC_SKIP_TEST(reason) instead of passing silently.
//
// How a skip is reported (tests/main.cpp installs the counting plugin):
// - the test prints "SKIPPED: Group.Name: reason" and ends (in its TEST body: the macro returns);
// - after CppUTest's own totals line, the runner prints "hybridloc-tests: N skipped";
// - a run whose every test was skipped (and none failed) exits kSkipExitCode, which tests/CMakeLists.txt
//   declares as each ctest entry's SKIP_RETURN_CODE: the device tests have entries of their own (groups
//   named RealDevice*), so ctest lists them as "Skipped", not "Passed";
// - .ci/run counts test cases from CppUTest's totals ("N ran", "F failures") and the "N skipped" lines:
//   passed = ran - failed - skipped.
#pragma once

namespace hybridloc::test {

constexpr int kSkipExitCode = 77;  // ctest's SKIP_RETURN_CODE for every suite (tests/CMakeLists.txt)

// Records that the running test is skipped and prints why. Use HYBRIDLOC_SKIP_TEST.
void mark_skipped(const char* reason);
// Tests skipped since the runner started.
int skipped_count();

}  // namespace hybridloc::test

// Skips the running test: only in a TEST body (it returns from it), before any check has failed.
#define HYBRIDLOC_SKIP_TEST(reason)          \
  do {                                       \
    ::hybridloc::test::mark_skipped(reason); \
    return;                                  \
  } while (0)
