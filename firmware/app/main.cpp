// hybridloc-fw: the localization service of the robot (docs/firmware.md).
//
//   hybridloc-fw --board robot|sim --map FILE [--config FILE] [--sim-world FILE|home]
//                [--sim-camera rendered|features] [--eigenspace FILE] (--stdio | --socket PATH)
// --eigenspace: the PCA-SIFT eigenspace the map's descriptors were made with (default: the source
// tree's data/pca_sift/eigenspace.bin; on the robot, where the package installs it).
//
// Boots (map image, devices), then answers JSON lines, one request one answer, on stdin/stdout or on
// a Unix stream socket (one client at a time), until {"cmd":"stop"} or the end of input. Start-up
// messages and the footprint go to stderr. Exit codes: 0 stopped, 1 usage, 2 the board cannot run,
// 3 I/O error on the command channel.
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "hybridloc/firmware/allocation_counter.h"
#include "hybridloc/firmware/board_registry.h"
#include "line_channel.h"
#include "regular_file.h"
#include "storage.h"

namespace hybridloc::firmware {
namespace {

struct Args {
  const char* board = nullptr;
  const char* map = nullptr;
  const char* config = nullptr;
  const char* sim_world = nullptr;
  const char* sim_camera = nullptr;
  const char* eigenspace = HYBRIDLOC_PCA_EIGENSPACE_PATH;
  const char* socket_path = nullptr;
  bool use_stdio = false;
};

int usage(const char* why) {
  std::fprintf(stderr,
               "hybridloc-fw: %s\n"
               "usage: hybridloc-fw --board NAME --map FILE [--config FILE] [--sim-world FILE|home]\n"
               "                    [--sim-camera rendered|features] [--eigenspace FILE]\n"
               "                    (--stdio | --socket PATH)\n"
               "boards linked into this program:\n",
               why);
  for (std::size_t i = 0; i < board_count(); ++i) {
    std::fprintf(stderr, "  %-6s %s\n", board_entry(i).name, board_entry(i).summary);
  }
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
    } else if (std::strcmp(k, "--eigenspace") == 0) {
      a->eigenspace = v;
    } else if (std::strcmp(k, "--socket") == 0) {
      a->socket_path = v;
    } else {
      *why = "unknown option";
      return false;
    }
  }
  if (a->board == nullptr || a->map == nullptr) {
    *why = "--board and --map are needed";
    return false;
  }
  if (a->use_stdio == (a->socket_path != nullptr)) {
    *why = "exactly one of --stdio and --socket PATH";
    return false;
  }
  return true;
}

#ifndef HYBRIDLOC_PCA_EIGENSPACE_PATH
#define HYBRIDLOC_PCA_EIGENSPACE_PATH "/usr/share/hybridloc/eigenspace.bin"
#endif

int listen_on(const char* path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (std::strlen(path) >= sizeof addr.sun_path) {
    std::fprintf(stderr, "hybridloc-fw: socket path too long: %s\n", path);
    return -1;
  }
  std::strncpy(addr.sun_path, path, sizeof addr.sun_path - 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  ::unlink(path);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 1) != 0) {
    std::fprintf(stderr, "hybridloc-fw: cannot listen on %s: %s\n", path, std::strerror(errno));
    ::close(fd);
    return -1;
  }
  return fd;
}

int run(int argc, char** argv) {
  Args a;
  const char* why = "";
  if (!parse_args(argc, argv, &a, &why)) return usage(why);
  const BoardEntry* entry = find_board(a.board);
  if (entry == nullptr) return usage("no board of that name is linked into this program");
  BoardOptions options;
  options.config_path = a.config;
  options.sim_world = a.sim_world;
  options.sim_camera = a.sim_camera;
  const char* board_error = "";
  Board* board = entry->make(options, &board_error);
  if (board == nullptr) {
    std::fprintf(stderr, "hybridloc-fw: board %s: %s\n", a.board, board_error);
    return 2;
  }
  FirmwareStorage& s = storage();
  char map_error[kMapReasonCapacity];
  const std::size_t map_bytes =
      read_regular_file("map file", a.map, s.map_image, sizeof s.map_image, map_error, sizeof map_error);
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
  s.service.boot(*board, config, a.map, Span<const std::uint8_t>(s.map_image, map_bytes), map_error, camera);
  std::fprintf(
      stderr,
      "hybridloc-fw: board %s, map %s (%s); static storage %zu bytes (service %zu of which camera path %zu, "
      "map image buffer %zu, eigenspace file %zu, calibration file %zu, line %zu, answer %zu)\n",
      a.board, a.map, s.service.map_loaded() ? "loaded" : "NOT loaded", sizeof(FirmwareStorage),
      sizeof s.service, sizeof(CameraPipeline), sizeof s.map_image, sizeof s.eigenspace, sizeof s.calibration,
      sizeof s.line, sizeof s.answer);
  ::signal(SIGPIPE, SIG_IGN);
  allocation_counter_arm();
  s.service.set_allocation_probe(&allocations_after_boot);

  if (a.use_stdio) {
    LineChannel ch(0, 1, s.line, sizeof s.line);
    return serve(ch, s.service, s.answer, sizeof s.answer) ? 0 : 3;
  }
  const int listener = listen_on(a.socket_path);
  if (listener < 0) return 3;
  while (!s.service.stop_requested()) {
    const int client = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "hybridloc-fw: accept: %s\n", std::strerror(errno));
      ::close(listener);
      return 3;
    }
    LineChannel ch(client, client, s.line, sizeof s.line);
    (void)serve(ch, s.service, s.answer, sizeof s.answer);  // a client that goes away is not an error
    ::close(client);
  }
  ::close(listener);
  ::unlink(a.socket_path);
  return 0;
}

}  // namespace
}  // namespace hybridloc::firmware

int main(int argc, char** argv) {
  return hybridloc::firmware::run(argc, argv);
}
