// Strict field splitting and number reading for the CARMEN text formats; whole-file reads.
#include "text_fields.h"

#include "hybridloc/carmen/log.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#if defined(HYBRIDLOC_CARMEN_HAVE_ZLIB)
#include <zlib.h>
#endif

namespace hybridloc::carmen {

bool gzip_supported() {
#if defined(HYBRIDLOC_CARMEN_HAVE_ZLIB)
  return true;
#else
  return false;
#endif
}

}  // namespace hybridloc::carmen

namespace hybridloc::carmen::detail {

namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

#if defined(HYBRIDLOC_CARMEN_HAVE_ZLIB)
bool read_gzip(const std::string& path, std::string* out, std::string* error) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) {
    *error = "cannot open " + path;
    return false;
  }
  out->clear();
  char buffer[1 << 16];
  for (;;) {
    const int n = gzread(f, buffer, sizeof(buffer));
    if (n < 0) {
      int code = 0;
      const char* msg = gzerror(f, &code);
      *error = "cannot decompress " + path + ": " + (msg != nullptr ? msg : "zlib error");
      gzclose(f);
      return false;
    }
    if (n == 0) break;
    out->append(buffer, static_cast<std::size_t>(n));
  }
  gzclose(f);
  return true;
}
#endif

}  // namespace

void split_fields(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) fields->push_back(line.substr(start, i - start));
  }
}

bool parse_double(std::string_view field, double* out) {
  if (field.empty() || field.size() > 64) return false;
  char buf[65];
  field.copy(buf, field.size());
  buf[field.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + field.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_count(std::string_view field, std::size_t max, std::size_t* out) {
  if (field.empty() || field.size() > 12) return false;
  std::size_t v = 0;
  for (char c : field) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  if (v > max) return false;
  *out = v;
  return true;
}

std::string strprintf(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  if (n < 0) return std::string();
  if (static_cast<std::size_t>(n) < sizeof(buf)) return std::string(buf, static_cast<std::size_t>(n));
  std::string big(static_cast<std::size_t>(n) + 1, '\0');
  va_start(args, format);
  std::vsnprintf(big.data(), big.size(), format, args);
  va_end(args);
  big.resize(static_cast<std::size_t>(n));
  return big;
}

bool read_text_file(const std::string& path, std::string* out, std::string* error) {
  if (ends_with(path, ".gz")) {
#if defined(HYBRIDLOC_CARMEN_HAVE_ZLIB)
    return read_gzip(path, out, error);
#else
    *error = path + ": compressed logs need zlib, which this build does not have; gunzip it first";
    return false;
#endif
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    *error = "is a directory, not a file";
    return false;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) {
    *error = "cannot read the file";
    return false;
  }
  *out = ss.str();
  return true;
}

}  // namespace hybridloc::carmen::detail
