// Helpers of the socket tests (test_firmware_socket*.cpp): run the built hybridloc-fw with the sim
// board as a child process (its descriptors chosen by the test), connect to its socket, ask it.
// Include before CppUTest's header.
#pragma once

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/algo/map_model.h"
#include "hybridloc/sim/map_builder.h"
#include "hybridloc/sim/simulator.h"
#include "hybridloc/sim/world.h"

namespace fwsock {
using namespace hybridloc;

#ifdef HYBRIDLOC_FW_BINARY
inline const char* fw_binary() {
  return HYBRIDLOC_FW_BINARY;
}
#else
inline const char* fw_binary() {
  return "/nonexistent/hybridloc-fw";
}
#endif

inline double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

inline bool has(const std::string& s, const char* text) {
  return s.find(text) != std::string::npos;
}

// The built-in home's map for the feature-level camera, built once per run (static storage).
inline algo::Map& features_map_storage() {
  static algo::Map map;
  return map;
}
inline char* features_map_buffer() {
  static char path[64];
  return path;
}
inline void remove_features_map() {
  if (features_map_buffer()[0] != '\0') unlink(features_map_buffer());
}
inline std::string features_map_path() {
  char* path = features_map_buffer();
  if (path[0] != '\0') return path;
  const sim::World world = sim::builtin_home();
  const sim::Simulator simulator(world);
  sim::MapBuildOptions options;
  algo::Map& map = features_map_storage();
  if (sim::build_map(simulator, options, &map) != Status::kOk) return "";
  std::vector<std::uint8_t> bytes(algo::map_image_bytes(map));
  std::size_t written = 0;
  if (algo::encode_map_image(map, Span<std::uint8_t>(bytes.data(), bytes.size()), &written) != Status::kOk) {
    return "";
  }
  char tmpl[] = "/tmp/hybridloc-fw-sock-map-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) return "";
  const bool ok = write(fd, bytes.data(), written) == static_cast<ssize_t>(written);
  close(fd);
  if (!ok) return "";
  std::snprintf(path, 64, "%s", tmpl);
  std::atexit(remove_features_map);
  return path;
}

// A private folder for one test's socket and files; removed (with what is left in it) at the end.
struct TempDir {
  char path[64];
  TempDir() {
    std::snprintf(path, sizeof path, "/tmp/hybridloc-fw-sock-XXXXXX");
    if (mkdtemp(path) == nullptr) path[0] = '\0';
  }
  std::string file(const char* name) const { return std::string(path) + "/" + name; }
  ~TempDir() {
    const std::string cmd = std::string("rm -rf ") + path;
    if (path[0] != '\0') (void)std::system(cmd.c_str());
  }
};

// How the child's standard descriptors are set up.
struct Stdio {
  bool close_stdin = false;
  bool close_stdout = false;
  int stdin_fd = -1;        // else /dev/null (or closed)
  std::string stderr_path;  // "" : /dev/null
  mode_t umask_value = 022;
};

// The children a test started and has not waited for (plain storage: CppUTest's leak check).
inline pid_t* running_children() {
  static pid_t pids[64];
  return pids;
}
inline void forget_child(pid_t pid) {
  for (int i = 0; i < 64; ++i) {
    if (running_children()[i] == pid) running_children()[i] = 0;
  }
}
// Kills what a failed test left running (a TEST_GROUP's teardown calls it).
inline void kill_children() {
  for (int i = 0; i < 64; ++i) {
    const pid_t pid = running_children()[i];
    if (pid <= 0) continue;
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    running_children()[i] = 0;
  }
}

// Starts hybridloc-fw with `args` (after the program name); the child's pid.
inline pid_t spawn(const std::vector<std::string>& args, const Stdio& io = Stdio()) {
  std::vector<std::string> all = {fw_binary()};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid > 0) {
    for (int i = 0; i < 64; ++i) {
      if (running_children()[i] == 0) {
        running_children()[i] = pid;
        break;
      }
    }
  }
  if (pid != 0) return pid;
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  const int null_fd = open("/dev/null", O_RDWR);
  const int err_fd =
      io.stderr_path.empty() ? null_fd : open(io.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(io.stdin_fd >= 0 ? io.stdin_fd : null_fd, 0);
  dup2(null_fd, 1);
  dup2(err_fd, 2);
  if (io.close_stdin) close(0);
  if (io.close_stdout) close(1);
  for (int fd = 3; fd < 1024; ++fd) close(fd);
  umask(io.umask_value);
  execv(argv[0], argv.data());
  _exit(127);
}

// The exit code of `pid` (waited for up to `timeout_s`, then killed: -1); -2 killed by a signal.
inline int wait_exit(pid_t pid, double timeout_s = 20.0) {
  const double end = now_s() + timeout_s;
  int status = 0;
  while (now_s() < end) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      forget_child(pid);
      return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    }
    usleep(10000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  forget_child(pid);
  return -1;
}

inline int connect_to(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Connects once the service listens (it boots first); -1 after `timeout_s`.
inline int wait_connect(const std::string& path, double timeout_s = 15.0) {
  const double end = now_s() + timeout_s;
  while (now_s() < end) {
    const int fd = connect_to(path);
    if (fd >= 0) return fd;
    usleep(20000);
  }
  return -1;
}

inline bool send_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    ssize_t w = send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (w < 0 && errno == ENOTSOCK) w = write(fd, text.data() + done, text.size() - done);  // a pipe
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  return true;
}

// One line from `fd` within `timeout_s` ("" on timeout or end of stream), without its newline.
inline std::string read_line(int fd, double timeout_s = 10.0) {
  std::string line;
  const double end = now_s() + timeout_s;
  for (;;) {
    const double left = end - now_s();
    if (left <= 0) return "";
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left * 1000.0) + 1) <= 0) continue;
    char c = 0;
    const ssize_t r = read(fd, &c, 1);
    if (r <= 0) return line.empty() ? "" : line;
    if (c == '\n') return line;
    line += c;
  }
}

// True when the peer closed (read gives 0) within `timeout_s`.
inline bool closed_by_peer(int fd, double timeout_s = 5.0) {
  const double end = now_s() + timeout_s;
  while (now_s() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    char buf[4096];
    const ssize_t r = read(fd, buf, sizeof buf);
    if (r <= 0) return true;
  }
  return false;
}

inline std::string ask(int fd, const std::string& request, double timeout_s = 10.0) {
  if (!send_all(fd, request + "\n")) return "";
  return read_line(fd, timeout_s);
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline bool exists(const std::string& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0;
}

inline long number(const std::string& answer, const char* key) {
  const std::string k = std::string("\"") + key + "\":";
  const std::size_t at = answer.find(k);
  return at == std::string::npos ? -1 : std::strtol(answer.c_str() + at + k.size(), nullptr, 10);
}

// The sim board's pty-link folders (/tmp/hybridloc-fw-XXXXXX/ttyLMS0) made since `since` (wall
// clock) whose pty `pid` has open (a folder a killed process left may name a pty number in use again).
inline std::vector<std::string> sim_board_dirs(pid_t pid, time_t since) {
  std::vector<std::string> open_ptys;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd/";
  for (int fd = 0; fd < 256; ++fd) {
    char target[256];
    const ssize_t n = readlink((fd_dir + std::to_string(fd)).c_str(), target, sizeof target - 1);
    if (n > 0) open_ptys.emplace_back(target, static_cast<std::size_t>(n));
  }
  std::vector<std::string> dirs;
  FILE* ls = popen("ls -d /tmp/hybridloc-fw-?????? 2>/dev/null", "r");
  char line[256];
  while (ls != nullptr && fgets(line, sizeof line, ls) != nullptr) {
    std::string dir(line);
    if (!dir.empty() && dir.back() == '\n') dir.pop_back();
    struct stat st {};
    if (stat(dir.c_str(), &st) != 0 || st.st_mtime < since) continue;
    char target[256];
    const ssize_t n = readlink((dir + "/ttyLMS0").c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    const std::string pty(target, static_cast<std::size_t>(n));
    for (const std::string& o : open_ptys) {
      if (o == pty) {
        dirs.push_back(dir);
        break;
      }
    }
  }
  if (ls != nullptr) pclose(ls);
  return dirs;
}

// The number of open descriptors of `pid` and its resident memory, kB.
inline int fd_count(pid_t pid) {
  int n = 0;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd/";
  for (int fd = 0; fd < 1024; ++fd) {
    struct stat st {};
    if (lstat((fd_dir + std::to_string(fd)).c_str(), &st) == 0) ++n;
  }
  return n;
}
inline long rss_kb(pid_t pid) {
  const std::string s = slurp("/proc/" + std::to_string(pid) + "/status");
  const std::size_t at = s.find("VmRSS:");
  return at == std::string::npos ? -1 : std::strtol(s.c_str() + at + 6, nullptr, 10);
}

}  // namespace fwsock
