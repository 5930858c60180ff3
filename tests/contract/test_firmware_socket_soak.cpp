// Soak: the built hybridloc-fw on its socket under 10,000 mixed requests (health mostly, a few
// localizations, malformed lines, over-long lines, unknown commands) from several clients that
// connect, pipeline, vanish (with a request unanswered or not) and stall (idle, a line never
// finished, answers never read) at random (seeded, bounded in requests and time). Every request a
// client waits for is answered or refused, every staller is closed by the service, the service's
// descriptors and resident memory do not grow between the warm-up and the end, and nothing is
// allocated after boot.
#include <deque>

#include "hybridloc/algo/rng.h"
#include "test_firmware_socket_support.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace fwsock;

namespace {

constexpr int kRequests = 10000;
constexpr int kNormalClients = 5;
constexpr int kMaxLocalizations = 12;
constexpr int kStallers = 3;  // at once: with the normal clients, the service's capacity
constexpr double kTimeLimitS = 50.0;

enum class Kind { kHealth, kLocalize, kMalformed, kTooLong, kUnknown };
enum class Stall { kIdle, kUnfinishedLine, kNotReading };

struct Client {
  int fd = -1;
  std::string in;
  std::deque<Kind> waiting;  // requests sent, answers not yet read
  double since_s = 0.0;      // the oldest waiting request's send time
};

struct Staller {
  int fd = -1;
  Stall kind = Stall::kIdle;
  double start_s = 0.0;
  std::size_t sent = 0;
};

struct Tally {
  int sent = 0;
  int answered = 0;
  int refused = 0;    // "too many clients"
  int abandoned = 0;  // sent by a client that then vanished without reading
  int localizations = 0;
  int vanished = 0;
  int stallers = 0;
  int stallers_closed = 0;
  int stallers_interrupted = 0;  // still stalling when a phase ended
  int stallers_refused = 0;      // refused at connect ("too many clients"), not a drop
};

std::string request_text(Kind k) {
  switch (k) {
    case Kind::kHealth:
      return "{\"cmd\":\"health\"}";
    case Kind::kLocalize:
      return "{\"cmd\":\"localize\"}";
    case Kind::kMalformed:
      return "{\"cmd\":\"health\",";
    case Kind::kTooLong:
      return "{\"cmd\":\"health\",\"pad\":\"" + std::string(1500, 'p') + "\"}";
    case Kind::kUnknown:
      return "{\"cmd\":\"dance\"}";
  }
  return "";
}

bool answer_fits(Kind k, const std::string& a) {
  if (a.empty() || a.front() != '{' || a.back() != '}') return false;
  switch (k) {
    case Kind::kHealth:
      return has(a, "\"status\":\"ok\"") && has(a, "\"allocations_after_boot\":0");
    case Kind::kLocalize:
      return has(a, "\"status\":\"localized\"") || has(a, "\"status\":\"ambiguous\"");
    case Kind::kMalformed:
      return has(a, "\"status\":\"error\"") && has(a, "malformed request");
    case Kind::kTooLong:
      return has(a, "request line too long");
    case Kind::kUnknown:
      return has(a, "\"status\":\"error\"");
  }
  return false;
}

class Soak {
 public:
  Soak(std::string sock, algo::Rng& rng) : sock_(std::move(sock)), rng_(rng) {}

  // Runs until `until` requests were answered or refused; false (with *why) on a broken promise.
  // Runs until `until` requests are answered or refused and at least `stallers_closed` stallers have
  // been closed by the service (how many stall in a run depends on its speed, not on the count).
  bool run(int until, std::string* why, int stallers_closed = 0);
  // Closes every client and staller and waits until the service has seen them go.
  void quiesce();
  const Tally& tally() const { return t_; }

 private:
  Kind pick(bool force_localize);
  void step_client(Client& c);
  bool read_client(Client& c, std::string* why);
  void maybe_start_staller();
  void step_staller(Staller& s);

  std::string sock_;
  algo::Rng& rng_;
  Client clients_[kNormalClients];
  Staller stallers_[kStallers];
  Tally t_;
  int next_staller_at_ = 300;
};

Kind Soak::pick(bool force_localize) {
  const double u = rng_.uniform();
  if (force_localize || (u < 0.002 && t_.localizations < kMaxLocalizations)) return Kind::kLocalize;
  if (u < 0.05) return Kind::kMalformed;
  if (u < 0.07) return Kind::kTooLong;
  if (u < 0.10) return Kind::kUnknown;
  return Kind::kHealth;
}

void Soak::step_client(Client& c) {
  if (c.fd < 0) {
    c.fd = connect_to(sock_);
    c.in.clear();
    if (c.fd < 0) return;
    fcntl(c.fd, F_SETFL, O_NONBLOCK);
  }
  if (!c.waiting.empty()) return;
  const double u = rng_.uniform();
  if (u < 0.01) {  // vanishes between requests
    close(c.fd);
    c.fd = -1;
    ++t_.vanished;
    return;
  }
  const int n = u < 0.06 ? 3 : 1;  // sometimes pipelined
  std::string text;
  for (int i = 0; i < n; ++i) {
    const Kind k = pick(t_.sent == 0);
    if (k == Kind::kLocalize) ++t_.localizations;
    text += request_text(k) + (rng_.uniform() < 0.5 ? "\r\n" : "\n");
    c.waiting.push_back(k);
  }
  t_.sent += n;
  c.since_s = now_s();
  const bool sent = send_all(c.fd, text);
  if (!sent || rng_.uniform() < 0.01) {  // vanishes with its requests unanswered
    t_.abandoned += static_cast<int>(c.waiting.size());
    c.waiting.clear();
    close(c.fd);
    c.fd = -1;
    ++t_.vanished;
  }
}

bool Soak::read_client(Client& c, std::string* why) {
  char buf[16384];
  const ssize_t r = read(c.fd, buf, sizeof buf);
  if (r <= 0 && !(r < 0 && errno == EAGAIN)) {  // closed by the service: only after "too many clients"
    *why = "the service closed a client with " + std::to_string(c.waiting.size()) + " requests unanswered";
    return c.waiting.empty();
  }
  if (r > 0) c.in.append(buf, static_cast<std::size_t>(r));
  for (std::size_t nl; (nl = c.in.find('\n')) != std::string::npos;) {
    const std::string line = c.in.substr(0, nl);
    c.in.erase(0, nl + 1);
    if (has(line, "too many clients (8)")) {
      t_.refused += static_cast<int>(c.waiting.size());
      c.waiting.clear();
      close(c.fd);
      c.fd = -1;
      return true;
    }
    if (c.waiting.empty() || !answer_fits(c.waiting.front(), line)) {
      *why = "an answer does not fit its request: " + line.substr(0, 300);
      return false;
    }
    c.waiting.pop_front();
    ++t_.answered;
    c.since_s = now_s();
  }
  return true;
}

void Soak::maybe_start_staller() {
  if (t_.answered + t_.refused < next_staller_at_) return;
  for (Staller& s : stallers_) {
    if (s.fd >= 0) continue;
    s.fd = connect_to(sock_);
    if (s.fd < 0) return;
    s.kind = static_cast<Stall>(rng_.below(3));
    s.start_s = now_s();
    s.sent = 0;
    const int size = 1 << 14;
    setsockopt(s.fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    fcntl(s.fd, F_SETFL, O_NONBLOCK);
    if (s.kind == Stall::kUnfinishedLine) (void)send_all(s.fd, "{\"cmd\":\"heal");
    ++t_.stallers;
    next_staller_at_ += 100 + static_cast<int>(rng_.below(200));
    return;
  }
}

// Reads what is there without blocking; true when the service refused the connection ("too many
// clients": that close is counted in clients_refused_full, not among the drops).
bool drained_refusal(int fd, bool* eof) {
  char buf[512];
  std::string seen;
  ssize_t r = 0;
  while ((r = read(fd, buf, sizeof buf)) > 0) {
    if (seen.size() < 4096) seen.append(buf, static_cast<std::size_t>(r));
  }
  *eof = r == 0;
  return has(seen, "too many clients");
}

void Soak::step_staller(Staller& s) {
  if (s.fd < 0) return;
  pollfd p{s.fd, POLLIN, 0};
  bool closed = false, refused = false, eof = false;
  if (s.kind == Stall::kNotReading) {
    const std::string burst = "{\"cmd\":\"health\"}\n{\"cmd\":\"health\"}\n{\"cmd\":\"health\"}\n";
    const ssize_t w = send(s.fd, burst.data(), burst.size(), MSG_NOSIGNAL);
    closed = w < 0 && errno != EAGAIN;
    (void)poll(&p, 1, 0);
    closed = closed || (p.revents & (POLLHUP | POLLERR)) != 0;
    if (closed) refused = drained_refusal(s.fd, &eof);  // it reads nothing else: only after the close
  } else if (poll(&p, 1, 0) > 0) {
    refused = drained_refusal(s.fd, &eof);
    closed = eof || (p.revents & (POLLHUP | POLLERR)) != 0;
  }
  if (closed || now_s() - s.start_s > 15.0) {
    if (closed && refused) {
      ++t_.stallers_refused;
    } else if (closed) {
      ++t_.stallers_closed;
    }
    close(s.fd);
    s.fd = -1;
  }
}

bool Soak::run(int until, std::string* why, int stallers_closed) {
  const double start = now_s();
  while (t_.answered + t_.refused < until || t_.stallers_closed < stallers_closed) {
    if (now_s() - start > kTimeLimitS) {
      *why = "out of time";
      return false;
    }
    maybe_start_staller();
    pollfd p[kNormalClients];
    for (int i = 0; i < kNormalClients; ++i) {
      step_client(clients_[i]);
      p[i] = pollfd{clients_[i].fd, POLLIN, 0};
    }
    for (Staller& s : stallers_) step_staller(s);
    (void)poll(p, kNormalClients, 20);
    for (int i = 0; i < kNormalClients; ++i) {
      Client& c = clients_[i];
      if (c.fd < 0 || p[i].revents == 0) continue;
      if (!read_client(c, why)) return false;
      if (!c.waiting.empty() && now_s() - c.since_s > 10.0) {
        *why = "a request waited 10 s for its answer";
        return false;
      }
    }
  }
  return true;
}

void Soak::quiesce() {
  for (Client& c : clients_) {
    while (c.fd >= 0 && !c.waiting.empty()) {
      std::string why;
      pollfd p{c.fd, POLLIN, 0};
      if (poll(&p, 1, 10000) <= 0 || !read_client(c, &why)) break;
    }
    if (c.fd >= 0) close(c.fd);
    c.fd = -1;
    c.waiting.clear();
  }
  for (Staller& s : stallers_) {
    if (s.fd >= 0) {
      close(s.fd);
      ++t_.stallers_interrupted;
    }
    s.fd = -1;
  }
  usleep(300000);
}

}  // namespace

TEST_GROUP(FirmwareSocketSoak){void teardown() override{kill_children();
}
}
;

TEST(FirmwareSocketSoak, TenThousandRequestsFromClientsThatStallAndVanishAreAllAnsweredWithoutGrowth) {
  TempDir dir;
  const std::string sock = dir.file("fw.sock");
  const std::string map = features_map_path();
  CHECK(!map.empty());
  const pid_t pid = spawn({"--board", "sim", "--sim-camera", "features", "--map", map, "--socket", sock,
                           "--client-idle-s", "0.8", "--line-timeout-s", "0.3"});
  const int probe = wait_connect(sock);
  CHECK_TEXT(probe >= 0, "hybridloc-fw did not listen");
  close(probe);
  algo::Rng rng(20261222);
  Soak soak(sock, rng);
  std::string why;
  const double t0 = now_s();
  CHECK_TEXT(soak.run(1000, &why), why.c_str());  // warm-up: a localization, every kind of client
  soak.quiesce();
  const int fds_warm = fd_count(pid);
  const long rss_warm = rss_kb(pid);
  CHECK_TEXT(soak.run(kRequests, &why, 10), why.c_str());
  soak.quiesce();
  const int fds_end = fd_count(pid);
  const long rss_end = rss_kb(pid);
  const int last = connect_to(sock);
  const std::string health = ask(last, "{\"cmd\":\"health\"}");
  close(last);
  kill(pid, SIGTERM);
  LONGS_EQUAL(0, wait_exit(pid));
  const Tally& t = soak.tally();
  std::printf(
      "\nsoak: %d requests sent, %d answered, %d refused (too many clients), %d abandoned by vanishing "
      "clients; "
      "%d localizations, %d vanishings, %d stallers (%d closed by the service, %d ended by the test, %d "
      "refused "
      "at connect); fds %d "
      "-> %d, VmRSS %ld -> %ld "
      "kB; %.1f s\nhealth: %s\n",
      t.sent, t.answered, t.refused, t.abandoned, t.localizations, t.vanished, t.stallers, t.stallers_closed,
      t.stallers_interrupted, t.stallers_refused, fds_warm, fds_end, rss_warm, rss_end, now_s() - t0,
      health.c_str());
  CHECK(t.answered + t.refused >= kRequests);
  LONGS_EQUAL(t.sent, t.answered + t.refused + t.abandoned);
  CHECK(t.localizations >= 2);
  CHECK(t.stallers_closed >= 10);
  LONGS_EQUAL(t.stallers, t.stallers_closed + t.stallers_interrupted + t.stallers_refused);
  LONGS_EQUAL(fds_warm, fds_end);
  CHECK_TEXT(rss_end - rss_warm <= 1024, "the service's resident memory grew by more than 1 MB");
  CHECK_TEXT(has(health, "\"allocations_after_boot\":0"), health.c_str());
  const long drops = number(health, "clients_dropped_idle") + number(health, "clients_dropped_slow_line") +
                     number(health, "clients_dropped_unread");
  LONGS_EQUAL_TEXT(t.stallers_closed, drops, health.c_str());  // every staller closed is counted
  CHECK_TEXT(t.refused == 0 || number(health, "clients_refused_full") > 0, health.c_str());
}
