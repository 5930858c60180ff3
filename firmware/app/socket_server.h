// The socket command channel (`--socket PATH`): a Unix stream socket that several clients use at once.
//
// - The path: never replaces what is not a stale socket of ours. A live socket (connect succeeds) or
//   the lock PATH.lock held (flock) by another process: "another hybridloc-fw serves PATH". A regular
//   file, directory, FIFO, symbolic link or device at PATH: refused by name. A socket nobody listens on
//   (connect: ECONNREFUSED) is replaced. The lock is kept for the process's life; the socket and the
//   lock are removed at exit.
// - Permissions: the socket is bound owner-only, then given --socket-group and --socket-mode
//   (default 0600). Every client is checked with SO_PEERCRED: root, the service's own user, anyone
//   when the mode lets others write, a member of the socket's group (its gid, or a supplementary group
//   from /proc/PID/status) when the mode lets the group write. A refused client gets one error line.
// - Fairness from fixed storage: kMaxClients slots, each with its own line buffer and framer (the
//   stdio channel's LineFramer). poll() over the listener, the stop signals and the clients; one
//   request per client per round, so a client waits for at most one request of each other client.
//   A client beyond capacity gets "too many clients (8)" and is closed. A client idle for idle_ms
//   (no byte in, no answer out), or whose line stays unfinished for line_timeout_ms, gets a message
//   and is closed. Answers are written with a bounded wait (write_wait_ms): a client that does not
//   read is dropped. Every refusal and drop is counted (ChannelCounters, in `health`).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>

#include "hybridloc/firmware/json_request.h"
#include "hybridloc/firmware/service.h"
#include "line_framer.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kMaxClients = 8;  // socket clients served at once
inline constexpr std::size_t kClientLineBytes =
    2 * (kRequestMaxBytes + 2);                              // a line and the next one's start
inline constexpr std::size_t kSocketPathCapacity = 108 + 8;  // sun_path and ".lock"
inline constexpr std::size_t kMaxPeerGroups = 64;            // supplementary groups read of a peer
inline constexpr int kPollRoundMaxMs = 1000;                 // longest wait of one poll round

struct SocketOptions {
  const char* path = nullptr;
  unsigned mode = 0600;                  // --socket-mode
  const char* group = nullptr;           // --socket-group (name or number), nullptr: the service's group
  std::uint32_t idle_ms = 60000;         // --client-idle-s
  std::uint32_t line_timeout_ms = 5000;  // --line-timeout-s: first byte of a line to its newline
  std::uint32_t write_wait_ms = 200;     // the longest an answer waits for a client to read
};

// Who may connect (the socket's owner, group and mode) and who did (SO_PEERCRED, /proc).
struct PeerPolicy {
  uid_t owner_uid = 0;
  gid_t group_gid = 0;
  unsigned mode = 0600;
};
struct PeerIdentity {
  uid_t uid = 0;
  gid_t gid = 0;
  const gid_t* groups = nullptr;  // supplementary groups
  std::size_t group_count = 0;
};
bool peer_allowed(const PeerPolicy& policy, const PeerIdentity& peer);
// The supplementary groups of the "Groups:" line of a /proc/PID/status text; how many were stored.
std::size_t parse_status_groups(const char* text, std::size_t size, gid_t* out, std::size_t capacity);

class SocketServer {
 public:
  // Claims the path, binds and listens with the options' permissions; false with *error set.
  bool open(const SocketOptions& options, char* error, std::size_t error_capacity);
  // Serves clients until `stop`, a stop signal (stop_fd) or a listener error; true unless the error.
  bool serve(LocalizationService& service, char* answer, std::size_t answer_capacity, int stop_fd);
  // Closes every client and the listener, removes the socket and the lock (also when open failed).
  void close_and_remove();
  const ChannelCounters& counters() const { return counters_; }

 private:
  struct Client {
    int fd = -1;
    char buffer[kClientLineBytes];
    LineFramer framer{buffer, sizeof buffer, kRequestMaxBytes};
    std::uint64_t active_ms = 0;      // last byte in or answer out
    std::uint64_t line_start_ms = 0;  // 0: no unfinished line
  };

  bool claim(char* error, std::size_t cap);
  bool bind_and_listen(char* error, std::size_t cap);
  int poll_round(int stop_fd, bool lines_waiting, int idle_wait_ms);  // idle_wait_ms -1: none
  void accept_clients();
  bool peer_ok(int fd);
  void read_client(Client& c, std::uint64_t now_ms);
  // One request of each client that has one, in rotating order; false when the service stops.
  bool answer_round(LocalizationService& service, JsonWriter& out, int stop_fd);
  void check_time_limits(std::uint64_t now_ms);
  int next_deadline_ms(std::uint64_t now_ms) const;
  bool write_answer(int fd, const char* text, std::size_t size);
  void refuse(int fd, const char* text);  // one error line, best effort, then closed
  void drop(Client& c, const char* text);

  SocketOptions options_;
  PeerPolicy policy_;
  char path_[kSocketPathCapacity] = {};
  char lock_path_[kSocketPathCapacity] = {};
  int lock_fd_ = -1;
  int listener_ = -1;
  bool bound_ = false;
  Client clients_[kMaxClients];
  std::size_t first_ = 0;  // where the next answer round starts
  ChannelCounters counters_;
};

}  // namespace hybridloc::firmware
