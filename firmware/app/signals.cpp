// Stop signals through a signalfd (see signals.h).
#include "signals.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

namespace hybridloc::firmware {
namespace {
int g_received = 0;
}  // namespace

bool standard_fds_open() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int n = ::open("/dev/null", O_RDWR);  // the lowest free descriptor: this one
    if (n != fd) {
      if (n >= 0) ::close(n);
      return false;
    }
  }
  return true;
}

int stop_signals_open() {
  ::signal(SIGPIPE, SIG_IGN);
  ::signal(SIGXFSZ, SIG_IGN);  // a file-size limit: the recording's write fails with EFBIG instead
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);  // the terminal or the session went away: stop cleanly as well
  if (::sigprocmask(SIG_BLOCK, &set, nullptr) != 0) return -1;
  return ::signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
}

int stop_signal(int fd) {
  if (g_received != 0 || fd < 0) return g_received;
  signalfd_siginfo info{};
  for (;;) {
    const ssize_t r = ::read(fd, &info, sizeof info);
    if (r < 0 && errno == EINTR) continue;
    if (r == static_cast<ssize_t>(sizeof info)) g_received = static_cast<int>(info.ssi_signo);
    return g_received;
  }
}

const char* stop_signal_name(int signo) {
  if (signo == SIGTERM) return "SIGTERM";
  if (signo == SIGINT) return "SIGINT";
  if (signo == SIGHUP) return "SIGHUP";
  return "signal";
}

}  // namespace hybridloc::firmware
