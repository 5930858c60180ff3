// The built hybridloc-fw on its socket (`--socket PATH`) as an attacker or a careless operator would
// use it: what is at the path, a second instance, the socket's permissions and who connects, clients
// that idle, stall or do not read, more clients than it serves, SIGTERM and SIGINT, closed standard
// descriptors. Each test is issue 23's repro; the service answers with a named refusal or the right
// behaviour.
#include <grp.h>
#include <pwd.h>

#include "test_firmware_socket_support.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace fwsock;

namespace {

const char* kHealth = "{\"cmd\":\"health\"}";

std::vector<std::string> service_args(const std::string& socket_path, std::vector<std::string> extra = {},
                                      const std::string& map = "/nonexistent/home.map") {
  std::vector<std::string> a = {"--board", "sim", "--sim-camera", "features",
                                "--map",   map,   "--socket",     socket_path};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs a second hybridloc-fw on `socket_path` to its end; its exit code and stderr.
int run_second(const TempDir& dir, const std::string& socket_path, std::string* errors) {
  Stdio io;
  io.stderr_path = dir.file("second.err");
  const int code = wait_exit(spawn(service_args(socket_path), io), 30.0);
  *errors = slurp(io.stderr_path);
  return code;
}

struct Service {
  pid_t pid = -1;
  int fd = -1;  // one client connected
  ~Service() {
    if (fd >= 0) close(fd);
    if (pid > 0) {
      kill(pid, SIGTERM);
      (void)wait_exit(pid, 10.0);
    }
  }
};

}  // namespace

TEST_GROUP(FirmwareSocket){void teardown() override{kill_children();
}
}
;

TEST(FirmwareSocket, ASecondInstanceRefusesALiveSocket) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  Service a;
  a.pid = spawn(service_args(sock));
  a.fd = wait_connect(sock);
  CHECK_TEXT(a.fd >= 0, "the first instance did not listen");
  std::string errors;
  LONGS_EQUAL_TEXT(3, run_second(dir, sock, &errors), errors.c_str());
  CHECK_TEXT(has(errors, ("another hybridloc-fw serves " + sock).c_str()), errors.c_str());
  // Without the lock (an instance that never took it): the socket answers connect, so it is live.
  CHECK(unlink((sock + ".lock").c_str()) == 0);
  LONGS_EQUAL_TEXT(3, run_second(dir, sock, &errors), errors.c_str());
  CHECK_TEXT(has(errors, ("another hybridloc-fw serves " + sock).c_str()), errors.c_str());
  // The first one is still reached, on the same socket.
  CHECK(has(ask(a.fd, kHealth), "\"status\":\"ok\""));
  const int b = connect_to(sock);
  CHECK(b >= 0);
  CHECK(has(ask(b, kHealth), "\"status\":\"ok\""));
  close(b);
}

TEST(FirmwareSocket, ARegularFileAtTheSocketPathIsNotReplaced) {
  TempDir dir;
  struct Case {
    const char* name;
    const char* kind;
  };
  const Case cases[] = {
      {"file", "a regular file"}, {"dir", "a directory"}, {"fifo", "a FIFO"}, {"link", "a symbolic link"}};
  std::ofstream(dir.file("file")) << "precious\n";
  CHECK(mkdir(dir.file("dir").c_str(), 0755) == 0);
  CHECK(mkfifo(dir.file("fifo").c_str(), 0644) == 0);
  CHECK(symlink(dir.file("file").c_str(), dir.file("link").c_str()) == 0);
  for (const Case& c : cases) {
    std::string errors;
    const std::string path = dir.file(c.name);
    LONGS_EQUAL_TEXT(3, run_second(dir, path, &errors), errors.c_str());
    const std::string want = path + " is " + c.kind + ", not a socket: refusing to replace it";
    CHECK_TEXT(has(errors, want.c_str()), errors.c_str());
    CHECK_TEXT(!exists(path + ".lock"), "the lock of a refused path is left behind");
  }
  STRCMP_EQUAL("precious\n", slurp(dir.file("file")).c_str());
  struct stat st {};
  CHECK(lstat(dir.file("dir").c_str(), &st) == 0 && S_ISDIR(st.st_mode));
  CHECK(lstat(dir.file("fifo").c_str(), &st) == 0 && S_ISFIFO(st.st_mode));
  CHECK(lstat(dir.file("link").c_str(), &st) == 0 && S_ISLNK(st.st_mode));
}

TEST(FirmwareSocket, AStaleSocketIsReplaced) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  const int stale = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  CHECK(bind(stale, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0);
  close(stale);  // bound, never listened: what a killed instance leaves
  Service s;
  s.pid = spawn(service_args(sock));
  s.fd = wait_connect(sock);
  CHECK_TEXT(s.fd >= 0, "the stale socket was not replaced");
  CHECK(has(ask(s.fd, kHealth), "\"status\":\"ok\""));
}

TEST(FirmwareSocket, TheSocketIsOwnerOnlyWhateverTheUmask) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  Stdio io;
  io.umask_value = 0;
  Service s;
  s.pid = spawn(service_args(sock), io);
  s.fd = wait_connect(sock);
  CHECK(s.fd >= 0);
  struct stat st {};
  CHECK(stat(sock.c_str(), &st) == 0);
  LONGS_EQUAL(0600, st.st_mode & 0777);
  // --socket-group and --socket-mode set them explicitly.
  const std::string sock2 = dir.file("group.sock");
  Service g;
  g.pid = spawn(service_args(sock2, {"--socket-mode", "0660", "--socket-group", "1"}), io);
  g.fd = wait_connect(sock2);
  CHECK(g.fd >= 0);
  CHECK(stat(sock2.c_str(), &st) == 0);
  LONGS_EQUAL(0660, st.st_mode & 0777);
  LONGS_EQUAL(1, st.st_gid);
}

TEST(FirmwareSocket, AUserTheModeDoesNotAllowIsRefused) {
  if (geteuid() != 0) return;  // needs root to become another user
  TempDir dir;
  CHECK(chmod(dir.path, 0755) == 0);
  const std::string sock = dir.file("fw.sock");
  Service s;
  s.pid = spawn(service_args(sock));
  s.fd = wait_connect(sock);
  CHECK(s.fd >= 0);
  // A careless operator opens the socket file to everyone; the service still checks who connects.
  CHECK(chmod(sock.c_str(), 0666) == 0);
  int pipe_fd[2];
  CHECK(pipe(pipe_fd) == 0);
  const pid_t child = fork();
  if (child == 0) {  // as nobody: connect, send stop, pass back what came
    std::string got = "could not become nobody";
    if (setgroups(0, nullptr) == 0 && setgid(65534) == 0 && setuid(65534) == 0) {
      const int fd = connect_to(sock);
      got = std::string("connect: ") + std::strerror(errno);
      if (fd >= 0) {
        (void)send_all(fd, "{\"cmd\":\"stop\"}\n");  // may fail: the refusal can come first
        got = read_line(fd, 5.0);
      }
    }
    (void)write(pipe_fd[1], got.data(), got.size());
    _exit(0);
  }
  close(pipe_fd[1]);
  std::string got;
  char buf[512];
  for (ssize_t n; (n = read(pipe_fd[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  close(pipe_fd[0]);
  waitpid(child, nullptr, 0);
  CHECK_TEXT(has(got, "\"status\":\"error\"") && has(got, "does not allow this user"),
             ("nobody got: " + got).c_str());
  const std::string health = ask(s.fd, kHealth);  // not stopped
  CHECK_TEXT(has(health, "\"status\":\"ok\""), health.c_str());
  LONGS_EQUAL(1, number(health, "clients_refused_peer"));
}

TEST(FirmwareSocket, AnIdleClientDoesNotLockOthersOut) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  Service s;
  s.pid = spawn(service_args(sock, {"--client-idle-s", "1", "--line-timeout-s", "0.5"}));
  s.fd = wait_connect(sock);  // connected and idle
  CHECK(s.fd >= 0);
  const int partial = connect_to(sock);  // a line begun and never finished
  CHECK(send_all(partial, "{\"cmd\":\"hea"));
  for (int i = 0; i < 3; ++i) {  // others come and go and are answered at once
    const int other = connect_to(sock);
    const double t0 = now_s();
    const std::string answer = ask(other, kHealth, 2.0);
    CHECK_TEXT(has(answer, "\"status\":\"ok\""), answer.c_str());
    CHECK(now_s() - t0 < 0.5);
    close(other);
  }
  const std::string unfinished = read_line(partial, 3.0);
  CHECK_TEXT(has(unfinished, "line unfinished after 500 ms: closing"), unfinished.c_str());
  close(partial);
  const std::string bye = read_line(s.fd, 3.0);  // the idle one is told and closed
  CHECK_TEXT(has(bye, "idle for 1000 ms: closing"), bye.c_str());
  CHECK(closed_by_peer(s.fd));
  const int last = connect_to(sock);
  const std::string health = ask(last, kHealth);
  LONGS_EQUAL(1, number(health, "clients_dropped_idle"));
  LONGS_EQUAL(1, number(health, "clients_dropped_slow_line"));
  close(last);
}

TEST(FirmwareSocket, AClientThatDoesNotReadIsDroppedAndOthersAreStillAnswered) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  Service s;
  s.pid = spawn(service_args(sock));
  s.fd = wait_connect(sock);
  CHECK(s.fd >= 0);
  const int greedy = connect_to(sock);
  const int size = 1 << 16;
  CHECK(setsockopt(greedy, SOL_SOCKET, SO_RCVBUF, &size, sizeof size) == 0);
  std::string burst;
  for (int i = 0; i < 2000; ++i) burst += std::string(kHealth) + "\n";
  fcntl(greedy, F_SETFL, O_NONBLOCK);  // sends what fits, never reads
  const double end = now_s() + 10.0;
  std::size_t sent = 0;
  bool others_answered = true;
  while (now_s() < end && !closed_by_peer(greedy, 0.0)) {
    const ssize_t w =
        send(greedy, burst.data() + sent % burst.size(), burst.size() - sent % burst.size(), MSG_NOSIGNAL);
    if (w > 0) sent += static_cast<std::size_t>(w);
    if (w < 0 && errno != EAGAIN) break;
    others_answered = others_answered && has(ask(s.fd, kHealth, 2.0), "\"status\":\"ok\"");
  }
  CHECK(others_answered);
  const std::string health = ask(s.fd, kHealth);
  LONGS_EQUAL_TEXT(1, number(health, "clients_dropped_unread"), health.c_str());
  close(greedy);
}

TEST(FirmwareSocket, ANinthClientIsToldTooManyClients) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  Service s;
  s.pid = spawn(service_args(sock));
  s.fd = wait_connect(sock);
  CHECK(s.fd >= 0);
  CHECK(has(ask(s.fd, kHealth), "\"status\":\"ok\""));
  std::vector<int> fds;
  for (int i = 0; i < 7; ++i) {
    fds.push_back(connect_to(sock));
    CHECK(has(ask(fds.back(), kHealth), "\"status\":\"ok\""));
  }
  const int ninth = connect_to(sock);
  const std::string refused = read_line(ninth, 3.0);
  CHECK_TEXT(has(refused, "too many clients (8)"), refused.c_str());
  CHECK(closed_by_peer(ninth));
  close(ninth);
  close(fds.back());  // one leaves: the next one gets in
  fds.pop_back();
  std::string answer;
  for (int attempt = 0; attempt < 50 && !has(answer, "\"status\":\"ok\""); ++attempt) {
    const int again = connect_to(sock);
    answer = ask(again, kHealth, 2.0);
    close(again);
  }
  CHECK_TEXT(has(answer, "\"status\":\"ok\""), answer.c_str());
  LONGS_EQUAL(1, number(ask(s.fd, kHealth), "clients_refused_full") >= 1 ? 1 : 0);
  for (int fd : fds) close(fd);
}

TEST(FirmwareSocket, SigtermRemovesTheSocketAndTemporaryFiles) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  const std::string map = features_map_path();
  CHECK(!map.empty());
  Stdio io;
  io.stderr_path = dir.file("fw.err");
  const time_t since = time(nullptr) - 1;
  const pid_t pid = spawn(service_args(sock, {}, map), io);
  const int fd = wait_connect(sock);
  CHECK(fd >= 0);
  CHECK(has(ask(fd, kHealth), "\"status\":\"ok\""));
  const std::vector<std::string> board_dirs = sim_board_dirs(pid, since);
  LONGS_EQUAL(1, board_dirs.size());
  CHECK(exists(board_dirs[0] + "/ttyLMS0"));
  // SIGTERM while a localization runs: it is finished and answered, then the service exits 0.
  CHECK(send_all(fd, "{\"cmd\":\"localize\"}\n"));
  usleep(50000);
  CHECK(kill(pid, SIGTERM) == 0);
  const std::string answer = read_line(fd, 20.0);
  CHECK_TEXT(has(answer, "\"status\":\"localized\""), answer.c_str());
  CHECK(closed_by_peer(fd));
  close(fd);
  LONGS_EQUAL(0, wait_exit(pid));
  CHECK_TEXT(!exists(sock), "the socket is left behind");
  CHECK_TEXT(!exists(sock + ".lock"), "the lock is left behind");
  CHECK_TEXT(!exists(board_dirs[0]), board_dirs[0].c_str());
  CHECK_TEXT(has(slurp(io.stderr_path), "SIGTERM: stopped"), slurp(io.stderr_path).c_str());
}

namespace {
// The stdio service started, then `signo` alone (stdin stays open) ends it with exit 0 and no file left.
void check_signal_stops_the_stdio_service(int signo) {
  TempDir dir;
  int in[2];
  CHECK(pipe(in) == 0);
  Stdio io;
  io.stdin_fd = in[0];
  io.stderr_path = dir.file("fw.err");
  const time_t since = time(nullptr) - 1;
  const pid_t pid =
      spawn({"--board", "sim", "--sim-camera", "features", "--map", "/nonexistent", "--stdio"}, io);
  close(in[0]);
  std::vector<std::string> board_dirs;
  for (int i = 0; i < 500 && board_dirs.empty(); ++i) {
    usleep(20000);
    if (has(slurp(io.stderr_path), "static storage")) board_dirs = sim_board_dirs(pid, since);
  }
  LONGS_EQUAL(1, board_dirs.size());
  CHECK(kill(pid, signo) == 0);  // stdin stays open: only the signal ends it
  LONGS_EQUAL(0, wait_exit(pid));
  close(in[1]);
  CHECK_TEXT(!exists(board_dirs[0]), board_dirs[0].c_str());
}
}  // namespace

TEST(FirmwareSocket, SigintStopsTheStdioServiceAndRemovesItsTemporaryFiles) {
  check_signal_stops_the_stdio_service(SIGINT);
}

TEST(FirmwareSocket, SighupStopsTheServiceCleanlyToo) {
  check_signal_stops_the_stdio_service(SIGHUP);
}

TEST(FirmwareSocket, ClosedStdoutDoesNotSendAnswersIntoTheCanBus) {
  TempDir dir;
  int in[2];
  CHECK(pipe(in) == 0);
  Stdio io;
  io.stdin_fd = in[0];
  io.close_stdout = true;
  io.stderr_path = dir.file("fw.err");
  const pid_t pid =
      spawn({"--board", "sim", "--sim-camera", "features", "--map", "/nonexistent", "--stdio"}, io);
  close(in[0]);
  for (int i = 0; i < 500 && !has(slurp(io.stderr_path), "static storage"); ++i) usleep(20000);
  char target[256] = {};
  const std::string fd1 = "/proc/" + std::to_string(pid) + "/fd/1";
  CHECK(readlink(fd1.c_str(), target, sizeof target - 1) > 0);
  STRCMP_EQUAL("/dev/null", target);  // not the CAN socketpair
  CHECK(send_all(in[1], std::string(kHealth) + "\n{\"cmd\":\"stop\"}\n"));
  LONGS_EQUAL(0, wait_exit(pid));
  close(in[1]);
  // Socket mode with stdin and stdout closed: the pan/tilt on its CAN socketpair still sweeps 8 views.
  const std::string sock = dir.file("fw.sock");
  const std::string map = features_map_path();
  Stdio closed;
  closed.close_stdin = true;
  closed.close_stdout = true;
  Service s;
  s.pid = spawn(service_args(sock, {}, map), closed);
  s.fd = wait_connect(sock);
  CHECK(s.fd >= 0);
  for (int fd = 0; fd <= 1; ++fd) {
    char t[256] = {};
    CHECK(readlink(("/proc/" + std::to_string(s.pid) + "/fd/" + std::to_string(fd)).c_str(), t,
                   sizeof t - 1) > 0);
    STRCMP_EQUAL("/dev/null", t);
  }
  const std::string answer = ask(s.fd, "{\"cmd\":\"localize\"}", 20.0);
  CHECK_TEXT(has(answer, "\"status\":\"localized\"") && has(answer, "\"views_planned\":8"), answer.c_str());
}
