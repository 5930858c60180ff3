// hybridloc-fw: the localization service of the robot (docs/firmware.md).
//
//   hybridloc-fw --board robot|sim|replay [--map FILE] [--config FILE] [--sim-world FILE|home]
//                [--sim-camera rendered|features] [--recording FILE.mcap] [--eigenspace FILE]
//                (--stdio | --socket PATH)
//                [--socket-mode OCTAL] [--socket-group NAME] [--client-idle-s S] [--line-timeout-s S]
//                [--record-dir DIR]
//   hybridloc-fw --help | -h | --version     (usage / version on stdout, exit 0)
// --record-dir: where record_start creates its recordings (default: the working directory).
// --eigenspace: the PCA-SIFT eigenspace the map's descriptors were made with (default: the source
// tree's data/pca_sift/eigenspace.bin; on the robot, where the package installs it).
//
// Boots (map image, devices), then answers JSON lines, one request one answer, on stdin/stdout or on
// a Unix stream socket (several clients, socket_server.h), until {"cmd":"stop"}, SIGTERM/SIGINT or
// the end of input; then removes the socket, its lock and the board's temporary files. Start-up
// messages and the footprint go to stderr. Exit codes: 0 stopped, 1 usage, 2 the board cannot run,
// 3 I/O error on the command channel (or its socket path refused).
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hybridloc/algo/map_image.h"
#include "hybridloc/base/program_options.h"
#include "hybridloc/firmware/allocation_counter.h"
#include "hybridloc/firmware/board_registry.h"
#include "line_channel.h"
#include "signals.h"
#include "socket_server.h"
#include "regular_file.h"
#include "storage.h"

namespace hybridloc::firmware {
namespace {

// The CPU time of the calling thread (the service's), microseconds.
std::uint64_t thread_cpu_us() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0;
  return static_cast<std::uint64_t>(t.tv_sec) * 1000000u + static_cast<std::uint64_t>(t.tv_nsec) / 1000u;
}

struct Args {
  const char* board = nullptr;
  const char* map = nullptr;
  const char* config = nullptr;
  const char* sim_world = nullptr;
  const char* sim_camera = nullptr;
  const char* recording = nullptr;
  const char* eigenspace = HYBRIDLOC_PCA_EIGENSPACE_PATH;
  const char* socket_path = nullptr;
  const char* socket_mode = nullptr;
  const char* socket_group = nullptr;
  const char* client_idle_s = nullptr;
  const char* line_timeout_s = nullptr;
  const char* record_dir = ".";
  bool use_stdio = false;
};

void print_usage(std::FILE* f) {
  std::fprintf(f,
               "usage: hybridloc-fw --board NAME [--map FILE] [--config FILE] [--sim-world FILE|home]\n"
               "                    [--sim-camera rendered|features] [--recording FILE.mcap]\n"
               "                    [--eigenspace FILE]\n"
               "                    (--stdio | --socket PATH)\n"
               "                    [--socket-mode OCTAL] [--socket-group NAME] [--client-idle-s S]\n"
               "                    [--line-timeout-s S] [--record-dir DIR]\n"
               "       hybridloc-fw --help | -h | --version\n"
               "boards linked into this program:\n");
  for (std::size_t i = 0; i < board_count(); ++i) {
    std::fprintf(f, "  %-6s %s\n", board_entry(i).name, board_entry(i).summary);
  }
}

int usage(const char* why) {
  std::fprintf(stderr, "hybridloc-fw: %s\n", why);
  print_usage(stderr);
  return 1;
}

bool parse_args(int argc, char** argv, Args* a, const char** why) {
  for (int i = 1; i < argc; ++i) {
    const char* k = argv[i];
    if (std::strcmp(k, "--stdio") == 0) {
      a->use_stdio = true;
      continue;
    }
    if (i + 1 >= argc) {
      *why = "an option is missing its value";
      return false;
    }
    const char* v = argv[++i];
    if (std::strcmp(k, "--board") == 0) {
      a->board = v;
    } else if (std::strcmp(k, "--map") == 0) {
      a->map = v;
    } else if (std::strcmp(k, "--config") == 0) {
      a->config = v;
    } else if (std::strcmp(k, "--sim-world") == 0) {
      a->sim_world = v;
    } else if (std::strcmp(k, "--sim-camera") == 0) {
      a->sim_camera = v;
    } else if (std::strcmp(k, "--recording") == 0) {
      a->recording = v;
    } else if (std::strcmp(k, "--eigenspace") == 0) {
      a->eigenspace = v;
    } else if (std::strcmp(k, "--socket") == 0) {
      a->socket_path = v;
    } else if (std::strcmp(k, "--socket-mode") == 0) {
      a->socket_mode = v;
    } else if (std::strcmp(k, "--socket-group") == 0) {
      a->socket_group = v;
    } else if (std::strcmp(k, "--client-idle-s") == 0) {
      a->client_idle_s = v;
    } else if (std::strcmp(k, "--line-timeout-s") == 0) {
      a->line_timeout_s = v;
    } else if (std::strcmp(k, "--record-dir") == 0) {
      a->record_dir = v;
    } else {
      *why = "unknown option";
      return false;
    }
  }
  if (a->board == nullptr) {
    *why = "--board is needed";
    return false;
  }
  if (a->use_stdio == (a->socket_path != nullptr)) {
    *why = "exactly one of --stdio and --socket PATH";
    return false;
  }
  struct stat st {};
  if (::stat(a->record_dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    *why = "--record-dir needs an existing directory";
    return false;
  }
  return true;
}

#ifndef HYBRIDLOC_PCA_EIGENSPACE_PATH
#define HYBRIDLOC_PCA_EIGENSPACE_PATH "/usr/share/hybridloc/eigenspace.bin"
#endif

// Seconds (a decimal, 0 < S <= one day) as milliseconds.
bool parse_seconds(const char* text, std::uint32_t* ms) {
  char* end = nullptr;
  const double sec = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(sec > 0.0) || sec > 86400.0) return false;
  const double rounded = sec * 1000.0 + 0.5;
  *ms = rounded < 1.0 ? 1u : static_cast<std::uint32_t>(rounded);
  return true;
}

// The socket channel's options from the arguments; false with *why for a bad value.
bool socket_options(const Args& a, SocketOptions* o, const char** why) {
  if (a.socket_path == nullptr) {
    const bool any = a.socket_mode != nullptr || a.socket_group != nullptr || a.client_idle_s != nullptr ||
                     a.line_timeout_s != nullptr;
    *why = "--socket-mode, --socket-group, --client-idle-s and --line-timeout-s need --socket PATH";
    return !any;
  }
  o->path = a.socket_path;
  o->group = a.socket_group;
  if (a.socket_mode != nullptr) {
    char* end = nullptr;
    const unsigned long m = std::strtoul(a.socket_mode, &end, 8);
    if (a.socket_mode[0] < '0' || a.socket_mode[0] > '7' || *end != '\0' || m > 0777) {
      *why = "--socket-mode needs an octal mode up to 0777 (e.g. 0600, 0660)";
      return false;
    }
    o->mode = static_cast<unsigned>(m);
  }
  if (a.client_idle_s != nullptr && !parse_seconds(a.client_idle_s, &o->idle_ms)) {
    *why = "--client-idle-s needs seconds (0 < S <= 86400)";
    return false;
  }
  if (a.line_timeout_s != nullptr && !parse_seconds(a.line_timeout_s, &o->line_timeout_ms)) {
    *why = "--line-timeout-s needs seconds (0 < S <= 86400)";
    return false;
  }
  return true;
}

// Reads the map and the camera path's files into static storage and boots the service.
void boot(const Args& a, Board* board, FirmwareStorage& s) {
  char map_error[kMapReasonCapacity];
  std::size_t map_bytes = 0;
  if (a.map != nullptr) {
    map_bytes =
        read_regular_file("map file", a.map, s.map_image, sizeof s.map_image, map_error, sizeof map_error);
  } else {  // the first mapping walk: nothing to localize in yet, recording works
    std::snprintf(map_error, sizeof map_error, "no map: started without --map (record mode only)");
  }
  // The camera path's files, unless the board's camera delivers features (its devices are made in
  // start(), so whether it has a camera at all is not known yet).
  static char eigenspace_error[kCameraReasonCapacity], calibration_error[kCameraReasonCapacity];
  CameraFiles camera;
  if (board->feature_camera() == nullptr) {
    const std::size_t n = read_regular_file("PCA-SIFT eigenspace", a.eigenspace, s.eigenspace,
                                            sizeof s.eigenspace, eigenspace_error, sizeof eigenspace_error);
    camera.eigenspace = Span<const std::uint8_t>(s.eigenspace, n);
    camera.eigenspace_error = eigenspace_error;
    const char* calib = board->geometry().calibration_path;
    if (calib != nullptr && calib[0] != '\0') {
      const std::size_t c =
          read_regular_file("stereo calibration", calib, s.calibration, sizeof s.calibration,
                            calibration_error, sizeof calibration_error);
      camera.calibration = Span<const char>(s.calibration, c);
      camera.calibration_error = calibration_error;
    }
  }
  ServiceConfig config;
  s.record_file.set_dir(a.record_dir);
  s.service.set_record_file(&s.record_file, Span<std::uint8_t>(s.record_message, sizeof s.record_message));
  s.service.boot(*board, config, a.map != nullptr ? a.map : "",
                 Span<const std::uint8_t>(s.map_image, map_bytes), map_error, camera);
  std::fprintf(
      stderr,
      "hybridloc-fw: board %s, map %s (%s); static storage %zu bytes (service %zu of which camera path %zu, "
      "map image buffer %zu, eigenspace file %zu, calibration file %zu, line %zu, answer %zu, socket "
      "clients %zu)\n",
      a.board, a.map != nullptr ? a.map : "(none)", s.service.map_loaded() ? "loaded" : "NOT loaded",
      sizeof(FirmwareStorage), sizeof s.service, sizeof(CameraPipeline), sizeof s.map_image,
      sizeof s.eigenspace, sizeof s.calibration, sizeof s.line, sizeof s.answer, sizeof s.server);
  std::fprintf(stderr,
               "hybridloc-fw: recorder: file buffer %zu, message buffer %zu, recorder %zu (in the service), "
               "record dir %s\n",
               sizeof s.record_buffer, sizeof s.record_message, sizeof(Recorder), a.record_dir);
}

// Answers on the command channel until stop, a stop signal or the end of input; the exit code.
int serve_channel(const Args& a, FirmwareStorage& s, int stop_fd) {
  if (a.use_stdio) {
    LineChannel ch(0, 1, s.line, sizeof s.line, stop_fd);
    return serve(ch, s.service, s.answer, sizeof s.answer) ? 0 : 3;
  }
  s.service.set_channel_counters(&s.server.counters());
  return s.server.serve(s.service, s.answer, sizeof s.answer, stop_fd) ? 0 : 3;
}

int run(int argc, char** argv) {
  const ProgramOption asked = find_program_option(argc, argv);
  if (asked == ProgramOption::kHelp) {
    print_usage(stdout);
    return 0;
  }
  if (asked == ProgramOption::kVersion) {
    print_version(stdout, "hybridloc-fw", algo::kMapImageFormatVersion);
    return 0;
  }
  Args a;
  const char* why = "";
  SocketOptions socket;
  if (!parse_args(argc, argv, &a, &why) || !socket_options(a, &socket, &why)) return usage(why);
  const BoardEntry* entry = find_board(a.board);
  if (entry == nullptr) return usage("no board of that name is linked into this program");
  const int stop_fd = stop_signals_open();  // before the board starts threads: they inherit the mask
  if (stop_fd < 0) {
    std::fprintf(stderr, "hybridloc-fw: cannot set up SIGTERM/SIGINT: %s\n", std::strerror(errno));
    return 2;
  }
  FirmwareStorage& s = storage();
  if (a.socket_path != nullptr) {  // claimed before any device opens: a second instance touches none
    char error[2 * kSocketPathCapacity + 96];
    if (!s.server.open(socket, error, sizeof error)) {
      std::fprintf(stderr, "hybridloc-fw: %s\n", error);
      s.server.close_and_remove();
      return 3;
    }
  }
  BoardOptions options;
  options.config_path = a.config;
  options.sim_world = a.sim_world;
  options.sim_camera = a.sim_camera;
  options.recording = a.recording;
  const char* board_error = "";
  Board* board = entry->make(options, &board_error);
  if (board == nullptr) {
    std::fprintf(stderr, "hybridloc-fw: board %s: %s\n", a.board, board_error);
    s.server.close_and_remove();
    return 2;
  }
  boot(a, board, s);
  allocation_counter_arm();
  s.service.set_allocation_probe(&allocations_after_boot);
  s.service.set_cpu_clock(&thread_cpu_us);
  const int code = serve_channel(a, s, stop_fd);
  const int signo = stop_signal(stop_fd);
  if (signo != 0) std::fprintf(stderr, "hybridloc-fw: %s: stopped\n", stop_signal_name(signo));
  s.server.close_and_remove();  // every exit path from here: socket, lock and the board's files
  board->shutdown();
  return code;
}

}  // namespace
}  // namespace hybridloc::firmware

int main(int argc, char** argv) {
  // Before anything opens a descriptor: a closed stdout must not become the CAN socket.
  if (!hybridloc::firmware::standard_fds_open()) return 2;
  return hybridloc::firmware::run(argc, argv);
}
