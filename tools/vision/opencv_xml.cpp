// OpenCV FileStorage XML 3 x 3 matrix reader (opencv_xml.h).
#include "opencv_xml.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hybridloc::vision {
namespace {

bool fail(std::string* error, const std::string& why) {
  if (error != nullptr) *error = why;
  return false;
}

// Text between <tag> and </tag> inside [from, to), or false.
bool element(const std::string& s, std::size_t from, std::size_t to, const std::string& tag,
             std::string* inner) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const std::size_t a = s.find(open, from);
  if (a == std::string::npos || a >= to) return false;
  const std::size_t b = s.find(close, a + open.size());
  if (b == std::string::npos || b > to) return false;
  *inner = s.substr(a + open.size(), b - a - open.size());
  return true;
}

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

}  // namespace

bool parse_opencv_matrix3(const std::string& text, const std::string& node, Matrix3* out,
                          std::string* error) {
  if (out == nullptr) return fail(error, "no output matrix");
  if (text.find("<opencv_storage>") == std::string::npos)
    return fail(error, "not an OpenCV FileStorage XML file");
  std::size_t start = std::string::npos;
  std::string name = node;
  if (!node.empty()) {
    start = text.find("<" + node + " ");
    if (start == std::string::npos) start = text.find("<" + node + ">");
    if (start == std::string::npos) return fail(error, "no node <" + node + ">");
  } else {
    const std::size_t t = text.find("type_id=\"opencv-matrix\"");
    if (t == std::string::npos) return fail(error, "no opencv-matrix node");
    start = text.rfind('<', t);
    const std::size_t sp = text.find_first_of(" >", start);
    name = text.substr(start + 1, sp - start - 1);
  }
  const std::size_t end = text.find("</" + name + ">", start);
  if (end == std::string::npos) return fail(error, "node <" + name + "> is not closed");
  std::string rows, cols, dt, data;
  if (!element(text, start, end, "rows", &rows) || !element(text, start, end, "cols", &cols) ||
      !element(text, start, end, "data", &data)) {
    return fail(error, "node <" + name + "> lacks rows, cols or data");
  }
  if (trim(rows) != "3" || trim(cols) != "3") {
    return fail(error, "node <" + name + "> is " + trim(rows) + " x " + trim(cols) + ", not 3 x 3");
  }
  if (element(text, start, end, "dt", &dt) && trim(dt) != "d" && trim(dt) != "f") {
    return fail(error, "node <" + name + "> has element type '" + trim(dt) + "', not d or f");
  }
  std::istringstream in(data);
  std::string tok;
  std::size_t n = 0;
  Matrix3 m{};
  while (in >> tok) {
    if (n == 9) return fail(error, "node <" + name + "> has more than 9 numbers");
    char* e = nullptr;
    errno = 0;
    const double v = std::strtod(tok.c_str(), &e);
    if (e == tok.c_str() || *e != '\0' || errno == ERANGE || !std::isfinite(v)) {
      return fail(error, "node <" + name + ">: '" + tok + "' is not a finite number");
    }
    m[n++] = v;
  }
  if (n != 9) return fail(error, "node <" + name + "> has " + std::to_string(n) + " numbers, not 9");
  *out = m;
  return true;
}

bool read_opencv_matrix3(const std::string& path, const std::string& node, Matrix3* out, std::string* error) {
  std::ifstream in(path);
  if (!in) return fail(error, path + ": cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string why;
  if (!parse_opencv_matrix3(ss.str(), node, out, &why)) return fail(error, path + ": " + why);
  return true;
}

}  // namespace hybridloc::vision
