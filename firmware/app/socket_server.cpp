// The socket command channel (see socket_server.h).
#include "socket_server.h"

#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "line_channel.h"
#include "signals.h"

namespace hybridloc::firmware {
namespace {

std::uint64_t now_ms() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1000u + static_cast<std::uint64_t>(t.tv_nsec) / 1000000u;
}

const char* file_kind(mode_t m) {
  if (S_ISREG(m)) return "a regular file";
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISLNK(m)) return "a symbolic link";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a file of a known kind";
}

bool make_address(const char* path, sockaddr_un* addr) {
  *addr = sockaddr_un{};
  addr->sun_family = AF_UNIX;
  if (std::strlen(path) >= sizeof addr->sun_path) return false;
  std::memcpy(addr->sun_path, path, std::strlen(path) + 1);
  return true;
}

// Connects to the socket at `path`: 0 when something listens, else the errno.
int probe(const char* path) {
  sockaddr_un addr;
  if (!make_address(path, &addr)) return ENAMETOOLONG;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return errno;
  const int r = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int e = r == 0 ? 0 : errno;
  ::close(fd);
  return e;
}

bool resolve_group(const char* name, gid_t* gid) {
  char* end = nullptr;
  const unsigned long n = std::strtoul(name, &end, 10);
  if (name[0] != '\0' && *end == '\0') {
    *gid = static_cast<gid_t>(n);
    return true;
  }
  const group* g = ::getgrnam(name);  // before boot ends: may allocate
  if (g == nullptr) return false;
  *gid = g->gr_gid;
  return true;
}

enum class Written { kOk, kGone, kTimedOut };

Written write_bounded(int fd, const char* text, std::size_t size, std::uint32_t wait_ms) {
  const std::uint64_t deadline = now_ms() + wait_ms;
  const char nl = '\n';
  const char* parts[2] = {text, &nl};
  const std::size_t sizes[2] = {size, 1};
  for (int p = 0; p < 2; ++p) {
    std::size_t done = 0;
    while (done < sizes[p]) {
      const ssize_t w = ::send(fd, parts[p] + done, sizes[p] - done, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
        continue;
      }
      if (w < 0 && errno == EINTR) continue;
      if (w == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) return Written::kGone;
      const std::uint64_t now = now_ms();
      if (now >= deadline) return Written::kTimedOut;
      pollfd q{fd, POLLOUT, 0};
      (void)::poll(&q, 1, static_cast<int>(deadline - now));
    }
  }
  return Written::kOk;
}

}  // namespace

bool peer_allowed(const PeerPolicy& policy, const PeerIdentity& peer) {
  if (peer.uid == 0 || peer.uid == policy.owner_uid) return true;
  if ((policy.mode & 0002u) != 0) return true;  // others may write
  if ((policy.mode & 0020u) == 0) return false;
  if (peer.gid == policy.group_gid) return true;
  for (std::size_t i = 0; i < peer.group_count; ++i) {
    if (peer.groups[i] == policy.group_gid) return true;
  }
  return false;
}

std::size_t parse_status_groups(const char* text, std::size_t size, gid_t* out, std::size_t capacity) {
  static constexpr char kKey[] = "\nGroups:";
  const std::size_t key_size = sizeof kKey - 1;
  std::size_t at = 0;
  while (at + key_size <= size && std::memcmp(text + at, kKey, key_size) != 0) ++at;
  if (at + key_size > size) return 0;
  std::size_t n = 0;
  for (std::size_t i = at + key_size; i < size && text[i] != '\n' && n < capacity;) {
    if (text[i] < '0' || text[i] > '9') {
      ++i;
      continue;
    }
    unsigned long v = 0;
    for (; i < size && text[i] >= '0' && text[i] <= '9'; ++i)
      v = v * 10u + static_cast<unsigned>(text[i] - '0');
    out[n++] = static_cast<gid_t>(v);
  }
  return n;
}

bool SocketServer::open(const SocketOptions& options, char* error, std::size_t cap) {
  options_ = options;
  sockaddr_un addr;
  if (!make_address(options.path, &addr)) {
    std::snprintf(error, cap, "socket path too long (%zu bytes at most): %s", sizeof addr.sun_path - 1,
                  options.path);
    return false;
  }
  std::snprintf(path_, sizeof path_, "%s", options.path);
  std::snprintf(lock_path_, sizeof lock_path_, "%s.lock", options.path);
  policy_.owner_uid = ::geteuid();
  policy_.group_gid = ::getegid();
  policy_.mode = options.mode & 0777u;
  if (options.group != nullptr && !resolve_group(options.group, &policy_.group_gid)) {
    std::snprintf(error, cap, "--socket-group %s: no such group", options.group);
    return false;
  }
  return claim(error, cap) && bind_and_listen(error, cap);
}

bool SocketServer::claim(char* error, std::size_t cap) {
  const int fd = ::open(lock_path_, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0600);
  if (fd < 0) {
    std::snprintf(error, cap, "lock %s: %s", lock_path_,
                  errno == ELOOP ? "is a symbolic link: refusing to follow it" : std::strerror(errno));
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    std::snprintf(error, cap, "lock %s is %s, not a lock file: refusing to use it", lock_path_,
                  file_kind(st.st_mode));
    ::close(fd);
    return false;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    std::snprintf(error, cap, "another hybridloc-fw serves %s (it holds %s)", path_, lock_path_);
    ::close(fd);
    return false;
  }
  lock_fd_ = fd;
  if (::lstat(path_, &st) != 0) {
    if (errno == ENOENT) return true;
    std::snprintf(error, cap, "%s: %s", path_, std::strerror(errno));
    return false;
  }
  if (!S_ISSOCK(st.st_mode)) {
    std::snprintf(error, cap, "%s is %s, not a socket: refusing to replace it", path_, file_kind(st.st_mode));
    return false;
  }
  const int e = probe(path_);
  if (e == 0) {
    std::snprintf(error, cap, "another hybridloc-fw serves %s", path_);
    return false;
  }
  if (e != ECONNREFUSED || ::unlink(path_) != 0) {  // only a stale socket is replaced
    std::snprintf(error, cap, "%s is a socket that cannot be probed or removed (%s): refusing to replace it",
                  path_, std::strerror(e != ECONNREFUSED ? e : errno));
    return false;
  }
  return true;
}

bool SocketServer::bind_and_listen(char* error, std::size_t cap) {
  sockaddr_un addr;
  (void)make_address(path_, &addr);
  listener_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listener_ < 0) {
    std::snprintf(error, cap, "socket: %s", std::strerror(errno));
    return false;
  }
  const mode_t old = ::umask(0177);  // owner-only from the start, whatever the umask
  const int b = ::bind(listener_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int bind_errno = errno;
  ::umask(old);
  if (b != 0) {
    std::snprintf(error, cap, "cannot bind %s: %s", path_, std::strerror(bind_errno));
    return false;
  }
  bound_ = true;
  if (options_.group != nullptr && ::chown(path_, static_cast<uid_t>(-1), policy_.group_gid) != 0) {
    std::snprintf(error, cap, "--socket-group %s: chgrp %s: %s", options_.group, path_, std::strerror(errno));
    return false;
  }
  if (::chmod(path_, policy_.mode) != 0 || ::listen(listener_, static_cast<int>(kMaxClients)) != 0) {
    std::snprintf(error, cap, "cannot listen on %s: %s", path_, std::strerror(errno));
    return false;
  }
  return true;
}

void SocketServer::close_and_remove() {
  for (Client& c : clients_) {
    if (c.fd >= 0) ::close(c.fd);
    c.fd = -1;
  }
  if (listener_ >= 0) ::close(listener_);
  listener_ = -1;
  if (bound_) ::unlink(path_);
  bound_ = false;
  if (lock_fd_ >= 0) {
    ::unlink(lock_path_);  // while still holding it
    ::close(lock_fd_);
  }
  lock_fd_ = -1;
}

bool SocketServer::serve(LocalizationService& service, char* answer, std::size_t answer_capacity,
                         int stop_fd) {
  JsonWriter out{Span<char>(answer, answer_capacity)};
  bool answered = false;
  std::uint64_t idle_ms = now_ms();
  while (!service.stop_requested()) {
    const int idle_wait = service.idle_wait_ms();
    if (poll_round(stop_fd, answered, idle_wait) < 0) return false;
    if (stop_signal(stop_fd) != 0) break;
    answered = false;
    for (Client& c : clients_) answered = answered || (c.fd >= 0 && c.framer.ready());
    if (answered && !answer_round(service, out, stop_fd)) break;
    // While recording: a scan every idle_wait ms, between the rounds of requests.
    if (idle_wait >= 0 && now_ms() - idle_ms >= static_cast<std::uint64_t>(idle_wait)) {
      service.idle();
      idle_ms = now_ms();
    }
    check_time_limits(now_ms());
  }
  return true;
}

int SocketServer::poll_round(int stop_fd, bool lines_waiting, int idle_wait_ms) {
  pollfd p[2 + kMaxClients];
  std::size_t slot[kMaxClients];
  p[0] = pollfd{listener_, POLLIN, 0};
  p[1] = pollfd{stop_fd, POLLIN, 0};
  nfds_t n = 2;
  for (std::size_t i = 0; i < kMaxClients; ++i) {
    Client& c = clients_[i];
    std::size_t room = 0;
    if (c.fd < 0 || c.framer.finished()) continue;
    (void)c.framer.space(&room);
    if (room == 0) continue;  // full of whole lines: read again once they are answered
    slot[n - 2] = i;
    p[n++] = pollfd{c.fd, POLLIN, 0};
  }
  int timeout = lines_waiting ? 0 : next_deadline_ms(now_ms());
  if (idle_wait_ms >= 0 && idle_wait_ms < timeout) timeout = idle_wait_ms;
  const int r = ::poll(p, n, timeout);
  if (r < 0) return errno == EINTR ? 0 : -1;
  const std::uint64_t now = now_ms();
  for (nfds_t k = 2; k < n; ++k) {
    if (p[k].revents != 0) read_client(clients_[slot[k - 2]], now);
  }
  if ((p[0].revents & POLLIN) != 0) accept_clients();
  return r;
}

void SocketServer::read_client(Client& c, std::uint64_t now) {
  std::size_t room = 0;
  char* at = c.framer.space(&room);
  if (room == 0) return;
  const ssize_t r = ::read(c.fd, at, room);
  if (r < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) return;
  if (r <= 0) {
    c.framer.finish();  // gone (or reset): its last line, if any, is still answered
    return;
  }
  c.framer.commit(static_cast<std::size_t>(r));
  c.active_ms = now;
  if (!c.framer.partial()) {
    c.line_start_ms = 0;
  } else if (c.line_start_ms == 0) {
    c.line_start_ms = now;
  }
}

void SocketServer::accept_clients() {
  for (std::size_t k = 0; k < 2 * kMaxClients; ++k) {  // bounded: a flood waits for the next round
    const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    if (!peer_ok(fd)) {
      ++counters_.clients_refused_peer;
      char text[160];
      std::snprintf(text, sizeof text, "refused: the socket's mode %04o does not allow this user",
                    policy_.mode);
      refuse(fd, text);
      continue;
    }
    Client* free_slot = nullptr;
    for (Client& c : clients_) {
      if (c.fd < 0 && free_slot == nullptr) free_slot = &c;
    }
    if (free_slot == nullptr) {
      ++counters_.clients_refused_full;
      char text[64];
      std::snprintf(text, sizeof text, "too many clients (%zu)", kMaxClients);
      refuse(fd, text);
      continue;
    }
    ++counters_.clients_accepted;
    free_slot->fd = fd;
    free_slot->framer.reset();
    free_slot->active_ms = now_ms();
    free_slot->line_start_ms = 0;
  }
}

bool SocketServer::peer_ok(int fd) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) return false;
  PeerIdentity peer;
  peer.uid = cred.uid;
  peer.gid = cred.gid;
  if (peer_allowed(policy_, peer)) return true;
  if ((policy_.mode & 0020u) == 0) return false;
  // The supplementary groups, from /proc (no user database lookup, no heap).
  static char status[4096];
  static gid_t groups[kMaxPeerGroups];
  char proc_path[48];
  std::snprintf(proc_path, sizeof proc_path, "/proc/%d/status", static_cast<int>(cred.pid));
  const int sfd = ::open(proc_path, O_RDONLY | O_CLOEXEC);
  if (sfd < 0) return false;
  const ssize_t n = ::read(sfd, status, sizeof status);
  ::close(sfd);
  if (n <= 0) return false;
  peer.groups = groups;
  peer.group_count = parse_status_groups(status, static_cast<std::size_t>(n), groups, kMaxPeerGroups);
  return peer_allowed(policy_, peer);
}

bool SocketServer::answer_round(LocalizationService& service, JsonWriter& out, int stop_fd) {
  for (std::size_t k = 0; k < kMaxClients; ++k) {
    Client& c = clients_[(first_ + k) % kMaxClients];
    if (c.fd < 0) continue;
    const char* line = nullptr;
    std::size_t size = 0;
    const LineFramer::Next n = c.framer.next(&line, &size);
    if (n == LineFramer::Next::kNeedMore) continue;
    if (n == LineFramer::Next::kEnd) {
      ::close(c.fd);  // the client is done
      c.fd = -1;
      continue;
    }
    if (answer_line(n, line, size, service, out) && !write_answer(c.fd, out.c_str(), out.size())) {
      ::close(c.fd);  // gone, or not reading its answers (counted)
      c.fd = -1;
      continue;
    }
    const std::uint64_t now = now_ms();
    c.active_ms = now;
    c.line_start_ms = c.framer.partial() ? (c.line_start_ms == 0 ? now : c.line_start_ms) : 0;
    if (service.stop_requested() || stop_signal(stop_fd) != 0) return false;  // answered, then stop
  }
  first_ = (first_ + 1) % kMaxClients;
  return true;
}

bool SocketServer::write_answer(int fd, const char* text, std::size_t size) {
  const Written w = write_bounded(fd, text, size, options_.write_wait_ms);
  if (w == Written::kTimedOut) ++counters_.clients_dropped_unread;
  return w == Written::kOk;
}

void SocketServer::refuse(int fd, const char* text) {
  char buf[256];
  JsonWriter out{Span<char>(buf, sizeof buf)};
  out.begin_object();
  out.field("status", "error");
  out.field("error", text);
  out.end_object();
  (void)write_bounded(fd, out.c_str(), out.size(), options_.write_wait_ms);
  ::close(fd);
}

void SocketServer::drop(Client& c, const char* text) {
  refuse(c.fd, text);
  c.fd = -1;
  c.line_start_ms = 0;
}

void SocketServer::check_time_limits(std::uint64_t now) {
  char text[96];
  for (Client& c : clients_) {
    if (c.fd < 0) continue;
    if (c.line_start_ms != 0 && now - c.line_start_ms >= options_.line_timeout_ms) {
      ++counters_.clients_dropped_slow_line;
      std::snprintf(text, sizeof text, "line unfinished after %u ms: closing", options_.line_timeout_ms);
      drop(c, text);
    } else if (!c.framer.ready() && now - c.active_ms >= options_.idle_ms) {
      ++counters_.clients_dropped_idle;
      std::snprintf(text, sizeof text, "idle for %u ms: closing", options_.idle_ms);
      drop(c, text);
    }
  }
}

int SocketServer::next_deadline_ms(std::uint64_t now) const {
  std::uint64_t wait = kPollRoundMaxMs;
  for (const Client& c : clients_) {
    if (c.fd < 0) continue;
    const std::uint64_t idle_end = c.active_ms + options_.idle_ms;
    wait = idle_end <= now ? 0 : (idle_end - now < wait ? idle_end - now : wait);
    if (c.line_start_ms != 0) {
      const std::uint64_t line_end = c.line_start_ms + options_.line_timeout_ms;
      wait = line_end <= now ? 0 : (line_end - now < wait ? line_end - now : wait);
    }
  }
  return static_cast<int>(wait);
}

}  // namespace hybridloc::firmware
