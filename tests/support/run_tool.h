// Runs a built tool binary from an end-to-end test: the command line, stdout and stderr together,
// and the exit code (-1 when it did not exit normally). Header-only; host test suites only.
#pragma once

#include <stdio.h>
#include <sys/wait.h>

#include <string>

namespace hybridloc::test {

struct ToolRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

inline ToolRun run_tool(const char* binary, const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(binary) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) r.output += buf;
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace hybridloc::test
