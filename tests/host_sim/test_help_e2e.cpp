// Every program of the build, and each of its subcommands, answers --help and -h with its usage on
// stdout and exit 0, and --version with the project version and the map image format it reads; an
// unknown option still fails with the usage on stderr. The built binaries are run (tests/CMakeLists.txt
// passes every hybridloc-* executable's path in HYBRIDLOC_PROGRAMS, ':'-separated, and the CMake project
// version in HYBRIDLOC_EXPECTED_VERSION).
#include <stdio.h>
#include <sys/wait.h>

#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

namespace {

#ifndef HYBRIDLOC_PROGRAMS
#define HYBRIDLOC_PROGRAMS ""
#endif
#ifndef HYBRIDLOC_EXPECTED_VERSION
#define HYBRIDLOC_EXPECTED_VERSION "(HYBRIDLOC_EXPECTED_VERSION is not defined)"
#endif

// Each program and its subcommands. A program of the build that is missing here fails the test.
struct Program {
  const char* name;
  std::vector<const char*> subcommands;
};
const Program kPrograms[] = {
    {"hybridloc-fw", {}},
    {"hybridloc-sim",
     {"experiments", "render", "poses", "generate", "record", "walk", "label-truth", "ablations", "steps"}},
    {"hybridloc-map", {"build", "check", "info", "draw", "export-grid"}},
    {"hybridloc-vision", {"match", "find", "stereo"}},
    {"hybridloc-carmen", {"eval", "info"}},
    {"hybridloc-ptu", {"enable", "disable", "goto", "home", "status", "trace"}},
    {"hybridloc-bench", {"localize", "features"}},
    {"hybridloc-calib", {"stereo", "check"}},  // built only with OpenCV
    {"hybridloc-train-pca", {}},
};
// Built in every host build (hybridloc-calib needs OpenCV).
const char* const kAlwaysBuilt[] = {"hybridloc-fw",     "hybridloc-sim",      "hybridloc-map",
                                    "hybridloc-vision", "hybridloc-carmen",   "hybridloc-ptu",
                                    "hybridloc-bench",  "hybridloc-train-pca"};

struct Found {
  const Program* program;
  std::string path;
};

std::string basename_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The built programs, each with its entry in kPrograms (nullptr when it has none).
std::vector<Found> built_programs() {
  std::vector<Found> found;
  const std::string all = HYBRIDLOC_PROGRAMS;
  std::size_t start = 0;
  while (start < all.size()) {
    std::size_t end = all.find(':', start);
    if (end == std::string::npos) end = all.size();
    const std::string path = all.substr(start, end - start);
    start = end + 1;
    if (path.empty()) continue;
    const Program* entry = nullptr;
    for (const Program& p : kPrograms) {
      if (basename_of(path) == p.name) entry = &p;
    }
    found.push_back({entry, path});
  }
  return found;
}

// Runs a command line with the two streams apart: stdout kept, stderr kept, the exit code.
struct Streams {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_all(const std::string& cmd, int* exit_code) {
  std::string text;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return text;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) text += buf;
  const int status = pclose(p);
  if (exit_code != nullptr) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return text;
}

Streams run_program(const std::string& path, const std::string& args) {
  Streams s;
  const std::string cmd = "'" + path + "' " + args + " </dev/null";
  s.out = read_all(cmd + " 2>/dev/null", &s.exit_code);
  s.err = read_all(cmd + " 2>&1 >/dev/null", nullptr);
  return s;
}

// Every command line to ask: the program alone and each subcommand.
std::vector<std::string> prefixes(const Program& p) {
  std::vector<std::string> all = {""};
  for (const char* sub : p.subcommands) all.push_back(std::string(sub) + " ");
  return all;
}

bool starts_with(const std::string& text, const std::string& head) {
  return text.compare(0, head.size(), head) == 0;
}

}  // namespace

TEST_GROUP(ProgramHelp){};

TEST(ProgramHelp, EveryProgramOfTheBuildIsListedWithItsSubcommands) {
  const std::vector<Found> found = built_programs();
  for (const Found& f : found) {
    CHECK_TEXT(f.program != nullptr,
               ("add " + basename_of(f.path) + " and its subcommands to kPrograms in this test").c_str());
  }
  for (const char* name : kAlwaysBuilt) {
    bool there = false;
    for (const Found& f : found) there = there || basename_of(f.path) == name;
    CHECK_TEXT(there, (std::string(name) + " is not among HYBRIDLOC_PROGRAMS").c_str());
  }
}

TEST(ProgramHelp, HelpAndDashHPrintTheUsageOnStdoutAndExitZero) {
  for (const Found& f : built_programs()) {
    if (f.program == nullptr) continue;
    for (const std::string& prefix : prefixes(*f.program)) {
      for (const char* flag : {"--help", "-h"}) {
        const std::string asked = std::string(f.program->name) + " " + prefix + flag;
        const Streams s = run_program(f.path, prefix + flag);
        LONGS_EQUAL_TEXT(0, s.exit_code, asked.c_str());
        CHECK_TEXT(starts_with(s.out, "usage:"), (asked + ": stdout is '" + s.out + "'").c_str());
        CHECK_TEXT(s.out.find(f.program->name) != std::string::npos, asked.c_str());
        CHECK_TEXT(s.err.empty(), (asked + ": stderr is '" + s.err + "'").c_str());
      }
    }
  }
}

TEST(ProgramHelp, VersionPrintsTheProjectVersionAndTheMapImageFormat) {
  for (const Found& f : built_programs()) {
    if (f.program == nullptr) continue;
    const std::string expected = std::string(f.program->name) + " " + HYBRIDLOC_EXPECTED_VERSION +
                                 " (map image format " +
                                 std::to_string(hybridloc::algo::kMapImageFormatVersion) + ")\n";
    for (const std::string& prefix : prefixes(*f.program)) {
      const std::string asked = std::string(f.program->name) + " " + prefix + "--version";
      const Streams s = run_program(f.path, prefix + "--version");
      LONGS_EQUAL_TEXT(0, s.exit_code, asked.c_str());
      STRCMP_EQUAL_TEXT(expected.c_str(), s.out.c_str(), asked.c_str());
      CHECK_TEXT(s.err.empty(), asked.c_str());
    }
  }
}

TEST(ProgramHelp, TheVersionIsTheCMakeProjectVersion) {
  STRCMP_EQUAL("0.1.0", HYBRIDLOC_EXPECTED_VERSION);  // project(hybridloc VERSION 0.1.0) in CMakeLists.txt
  LONGS_EQUAL(1, hybridloc::algo::kMapImageFormatVersion);
}

TEST(ProgramHelp, AnUnknownOptionFailsWithTheUsageOnStderr) {
  for (const Found& f : built_programs()) {
    if (f.program == nullptr) continue;
    const std::string asked = std::string(f.program->name) + " --no-such-option";
    const Streams s = run_program(f.path, "--no-such-option");
    CHECK_TEXT(s.exit_code == 1 || s.exit_code == 2,
               (asked + ": exit " + std::to_string(s.exit_code)).c_str());
    CHECK_TEXT(s.out.empty(), (asked + ": stdout is '" + s.out + "'").c_str());
    CHECK_TEXT(s.err.find("usage:") != std::string::npos, (asked + ": stderr is '" + s.err + "'").c_str());
  }
  // And a subcommand's unknown option (what `hybridloc-sim experiments --help` was before).
  for (const Found& f : built_programs()) {
    if (f.program == nullptr || std::strcmp(f.program->name, "hybridloc-sim") != 0) continue;
    const Streams s = run_program(f.path, "experiments --no-such-option");
    LONGS_EQUAL(2, s.exit_code);
    CHECK(s.err.find("unknown option '--no-such-option'") != std::string::npos);
    CHECK(s.err.find("usage:") != std::string::npos);
  }
}
