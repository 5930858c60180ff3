// Runs a built tool binary from an end-to-end test: the command line, stdout and stderr together,
// and the exit code (-1 when it did not exit normally). Header-only; host test suites only.
#pragma once

#include <stdio.h>
#include <sys/wait.h>

#include <string>
#include <vector>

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

// Runs a shell command line and returns its stdout line by line (without the newlines); *exit_code gets
// the exit code (-1 when it did not exit normally, or the command could not start).
inline std::vector<std::string> run_lines(const std::string& cmd, int* exit_code) {
  std::vector<std::string> lines;
  *exit_code = -1;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return lines;
  char buf[16384];
  while (fgets(buf, sizeof buf, p) != nullptr) {
    std::string line = buf;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    lines.push_back(line);
  }
  const int status = pclose(p);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return lines;
}

}  // namespace hybridloc::test
