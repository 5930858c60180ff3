// End to end: runs the built hybridloc-ptu binary with --sim (the simulated drives over a socketpair
// in its own process) and checks its output, its trace and its exit codes.
#include <stdio.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "hybridloc/hal/cia402.h"

#include "support/run_tool.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace {

using Run = hybridloc::test::ToolRun;

Run run_ptu(const std::string& args) {
#ifdef HYBRIDLOC_PTU_BINARY
  return hybridloc::test::run_tool(HYBRIDLOC_PTU_BINARY, args);
#else
  (void)args;
  FAIL("HYBRIDLOC_PTU_BINARY is not defined: the end-to-end test cannot find hybridloc-ptu");
  return Run();
#endif
}

bool has(const Run& r, const char* text) {
  return r.output.find(text) != std::string::npos;
}

// Every controlword (0x6040) the trace shows written by an expedited 2-byte SDO download
// ("60N#2B406000LLHH...", little-endian), in order.
std::string controlwords_written(const Run& r) {
  std::string list;
  for (std::size_t at = r.output.find("#2B406000"); at != std::string::npos;
       at = r.output.find("#2B406000", at + 1)) {
    const std::string lo = r.output.substr(at + 9, 2);
    const std::string hi = r.output.substr(at + 11, 2);
    const unsigned long cw = std::strtoul((hi + lo).c_str(), nullptr, 16);
    list += hybridloc::hal::cia402::controlword_command_name(
        hybridloc::hal::cia402::decode_controlword_command(static_cast<std::uint16_t>(cw)));
    list += ";";
  }
  return list;
}

}  // namespace

TEST_GROUP(PtuEndToEnd){};

TEST(PtuEndToEnd, GotoMovesTheSimulatedAxesAndStatusReportsThePositions) {
  const Run r = run_ptu("--sim goto 45 20 status");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, "at pan 45.00 deg tilt 20.00 deg"), r.output.c_str());
  CHECK_TEXT(has(r, "pan: node 5 position 45.00 deg (7854 counts) drive 'operation enabled'"),
             r.output.c_str());
  CHECK_TEXT(has(r, "tilt: node 6 position 20.00 deg (3491 counts)"), r.output.c_str());
}

TEST(PtuEndToEnd, TraceWritesCandumpLinesOfEveryFrame) {
  const Run r = run_ptu("--sim --trace - home");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, " sim0 000#8205"), r.output.c_str());              // NMT reset communication
  CHECK_TEXT(has(r, " sim0 705#00"), r.output.c_str());                // boot-up
  CHECK_TEXT(has(r, " sim0 605#2F60600001000000"), r.output.c_str());  // mode := Profile Position
  CHECK_TEXT(has(r, " sim0 000#0105"), r.output.c_str());              // NMT start
  CHECK_TEXT(has(r, "at pan 0.00 deg tilt 0.00 deg"), r.output.c_str());
}

TEST(PtuEndToEnd, ClearErrorsAndExitCodes) {
  const Run limits = run_ptu("--sim goto 200 0");
  CHECK_EQUAL(5, limits.exit_code);
  CHECK_TEXT(has(limits, "outside the limits"), limits.output.c_str());
  const Run usage = run_ptu("--sim goto 1");
  CHECK_EQUAL(1, usage.exit_code);
  const Run missing = run_ptu("--bus hlnocan3 status");
  CHECK_EQUAL(2, missing.exit_code);
  CHECK_TEXT(has(missing, "cannot open CAN interface 'hlnocan3'"), missing.output.c_str());
}

TEST(PtuEndToEnd, StatusReadsWithoutEverSendingEnableOperation) {
  const Run r = run_ptu("--sim --trace - status");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, "state: disabled"), r.output.c_str());
  CHECK_TEXT(has(r, "pan: node 5 position 0.00 deg (0 counts) drive 'switch on disabled'"), r.output.c_str());
  CHECK_TEXT(has(r, " sim0 000#0105"), r.output.c_str());      // NMT start
  CHECK_TEXT(has(r, " sim0 605#40416000"), r.output.c_str());  // statusword read
  CHECK_TEXT(!has(r, "#2B4060000F00"), r.output.c_str());      // no controlword 0x000F
  STRCMP_EQUAL("", controlwords_written(r).c_str());           // no controlword at all
}

TEST(PtuEndToEnd, DisableSendsShutdownOnly) {
  const Run r = run_ptu("--sim --trace - disable");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, "disabled"), r.output.c_str());
  STRCMP_EQUAL("shutdown;shutdown;", controlwords_written(r).c_str());
}

TEST(PtuEndToEnd, EnableThenGotoStillEnablesOperation) {
  const Run r = run_ptu("--sim --trace - goto 10 5");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TEXT(has(r, "#2B4060000F00"), r.output.c_str());
  CHECK_TEXT(has(r, "at pan 10.00 deg tilt 5.00 deg"), r.output.c_str());
}

TEST(PtuEndToEnd, GotoFailsWhenADriveRebootsMidMoveEvenThoughItComesBack) {
  const Run r = run_ptu("--sim --sim-reboot-tilt 100 goto 45 20 status");
  CHECK_EQUAL(4, r.exit_code);
  CHECK_TEXT(has(r, "move failed: node 6 rebooted"), r.output.c_str());
  CHECK_TEXT(!has(r, "at pan 45.00 deg"), r.output.c_str());
}

TEST(PtuEndToEnd, AHugeRebootDelayOrTraceDurationIsAUsageErrorNotAnOverflow) {
  Run r = run_ptu("--sim --sim-reboot-tilt 1e300 goto 10 5");
  LONGS_EQUAL_TEXT(1, r.exit_code, r.output.c_str());
  CHECK_TEXT(has(r, "--sim-reboot-tilt needs milliseconds in [0, 600000]"), r.output.c_str());
  r = run_ptu("--sim trace 1e19");
  LONGS_EQUAL_TEXT(1, r.exit_code, r.output.c_str());
  CHECK_TEXT(has(r, "trace needs a duration in seconds in [0, 86400]"), r.output.c_str());
  r = run_ptu("--sim trace -1");
  LONGS_EQUAL_TEXT(1, r.exit_code, r.output.c_str());
  r = run_ptu("--sim goto 1e308 0");  // refused as a usage error, not echoed with 300 digits
  LONGS_EQUAL_TEXT(1, r.exit_code, r.output.c_str());
  CHECK_TEXT(has(r, "goto needs two angles in degrees in [-360, 360]") && r.output.size() < 200,
             r.output.c_str());
}

TEST(PtuEndToEnd, ATraceThatCannotBeWrittenIsAFailureNotSuccess) {
  const Run r = run_ptu("--sim --trace /dev/full status");
  LONGS_EQUAL_TEXT(6, r.exit_code, r.output.c_str());
  CHECK_TEXT(has(r, "writing the trace to /dev/full failed: frames were lost"), r.output.c_str());
}
