// File I/O of hybridloc-map and loading an image into the tool's static Map.
// Called by map_tool.cpp and map_build.cpp.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "map_tool.h"

namespace hybridloc::tools {
namespace {
algo::Map g_map;                  // megabytes: static storage
algo::MapImageDecoder g_decoder;  // its scratch buffers are tens of kilobytes
}  // namespace

namespace {

// Opens path for reading without blocking (a FIFO without a writer, a device) and refuses what is
// not a regular file by name; -1 with *error otherwise.
int open_regular(const std::string& path, const char* what, std::size_t max_bytes, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    *error = "cannot open " + path + ": " + std::strerror(errno);
    return -1;
  }
  struct stat st {};
  std::string why;
  if (::fstat(fd, &st) != 0) {
    why = std::strerror(errno);
  } else if (S_ISDIR(st.st_mode)) {
    why = "a directory, not a regular file";
  } else if (S_ISFIFO(st.st_mode)) {
    why = "a FIFO, not a regular file";
  } else if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) {
    why = "a device, not a regular file";
  } else if (!S_ISREG(st.st_mode)) {
    why = "not a regular file";
  } else if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    why = std::to_string(st.st_size) + " bytes, more than the " + std::to_string(max_bytes) + " " + what +
          " may hold";
  } else {
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0 && ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) == 0) return fd;
    why = std::strerror(errno);
  }
  *error = path + ": " + why;
  ::close(fd);
  return -1;
}

}  // namespace

bool check_regular_file(const std::string& path, const char* what, std::size_t max_bytes,
                        std::string* error) {
  const int fd = open_regular(path, what, max_bytes, error);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

bool read_file_bytes(const std::string& path, const char* what, std::size_t max_bytes,
                     std::vector<std::uint8_t>* bytes, std::string* error) {
  const int fd = open_regular(path, what, max_bytes, error);
  if (fd < 0) return false;
  bytes->clear();
  std::uint8_t buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *error = "cannot read " + path + ": " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    if (bytes->size() + static_cast<std::size_t>(n) > max_bytes) {  // it grew while read
      *error = path + ": more than the " + std::to_string(max_bytes) + " bytes " + what + " may hold";
      ::close(fd);
      return false;
    }
    bytes->insert(bytes->end(), buf, buf + n);
  }
  ::close(fd);
  return true;
}

bool write_file_bytes(const std::string& path, const void* data, std::size_t size, std::string* error) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    *error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

int load_map_file(const std::string& path, LoadedMap* loaded, std::FILE* err) {
  std::string error;
  if (!read_file_bytes(path, "a map image", kMaxMapFileBytes, &loaded->bytes, &error)) {
    std::fprintf(err, "hybridloc-map: %s\n", error.c_str());
    return kMapFileError;
  }
  const Status s =
      g_decoder.decode(Span<const std::uint8_t>(loaded->bytes.data(), loaded->bytes.size()), &g_map);
  loaded->info = &g_decoder.info();
  loaded->map = &g_map;
  if (s != Status::kOk) {
    std::fprintf(err, "hybridloc-map: %s: invalid map image: %s (%s)\n", path.c_str(), g_decoder.reason(),
                 status_message(s));
    return kMapInvalidMap;
  }
  return kMapOk;
}

}  // namespace hybridloc::tools
