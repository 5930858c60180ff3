// The labelling page's HTTP server (label_server.h) on cpp-httplib: the token, the Host check, the
// fixed set of files, the body limit; serves until SIGINT or SIGTERM.
#include <pthread.h>
#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <httplib.h>

#include "hybridloc/mapping/mcap_recording.h"
#include "label_server.h"

namespace hybridloc::tools {
namespace {

// The served set: the page's files and their types. Nothing else under the directory is served.
const std::map<std::string, std::pair<std::string, std::string>>& page_files() {
  static const std::map<std::string, std::pair<std::string, std::string>> files = {
      {"/", {"index.html", "text/html; charset=utf-8"}},
      {"/index.html", {"index.html", "text/html; charset=utf-8"}},
      {"/label.js", {"label.js", "text/javascript; charset=utf-8"}},
      {"/label.css", {"label.css", "text/css; charset=utf-8"}},
  };
  return files;
}

bool read_text(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

// Compares without stopping at the first difference.
bool same_token(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

struct Guard {
  std::string token;
  std::vector<std::string> hosts;  // the Host headers accepted
};

// The checks of every request: 403 with a reason when one fails.
httplib::Server::HandlerResponse check_request(const Guard& guard, const httplib::Request& req,
                                               httplib::Response& res) {
  const std::string host = req.get_header_value("Host");
  bool host_ok = false;
  for (const std::string& h : guard.hosts) host_ok = host_ok || h == host;
  const std::string token =
      req.has_param("token") ? req.get_param_value("token") : req.get_header_value("X-Hybridloc-Token");
  const char* why = nullptr;
  if (!host_ok) why = "forbidden: the Host header must name this server (127.0.0.1:PORT or localhost:PORT)";
  if (why == nullptr && !same_token(token, guard.token)) why = "forbidden: a wrong or missing token";
  if (why == nullptr) return httplib::Server::HandlerResponse::Unhandled;
  res.status = 403;
  res.set_content(label_error_json(why), "application/json");
  return httplib::Server::HandlerResponse::Handled;
}

void set_reply(httplib::Response& res, const LabelReply& r) {
  res.status = r.status;
  res.set_content(r.body, "application/json");
  res.set_header("Cache-Control", "no-store");
}

void serve_image(LabelState* state, const httplib::Request& req, httplib::Response& res) {
  const std::string node = req.get_param_value("node");
  char* end = nullptr;
  const std::string view_text = req.get_param_value("view");
  const unsigned long view = std::strtoul(view_text.c_str(), &end, 10);
  if (view_text.empty() || end == nullptr || *end != '\0') {
    set_reply(res, LabelReply{400, label_error_json("image: needs node and view")});
    return;
  }
  const int step = req.get_param_value("thumb") == "1" ? 4 : 1;
  // Each image is read from the recording once (a pass over the file), then kept.
  const std::string key = node + '\n' + std::to_string(view) + '\n' + std::to_string(step);
  {
    std::lock_guard<std::mutex> lock(state->mutex);
    const auto hit = state->png_cache.find(key);
    if (hit != state->png_cache.end()) {
      res.set_content(hit->second, "image/png");
      res.set_header("Cache-Control", "private, max-age=3600");
      return;
    }
  }
  int w = 0, h = 0;
  std::vector<std::uint8_t> pixels;
  std::string error, png;
  if (!mapping::read_mcap_view_image(state->recording_path, state->topics, node, view, &w, &h, &pixels,
                                     &error) ||
      !encode_png_mono8(w, h, pixels, step, &png)) {
    res.status = 404;
    res.set_content(label_error_json(error.empty() ? "image: cannot encode the view's image" : error),
                    "application/json");
    return;
  }
  {
    std::lock_guard<std::mutex> lock(state->mutex);
    state->png_cache[key] = png;
  }
  res.set_content(png, "image/png");
  res.set_header("Cache-Control", "private, max-age=3600");
}

void add_routes(httplib::Server* server, LabelState* state, const std::string& page_dir, const Guard& guard) {
  for (const auto& [route, file] : page_files()) {
    const std::string path = page_dir + "/" + file.first, type = file.second, token = guard.token;
    server->Get(route, [path, type, token](const httplib::Request&, httplib::Response& res) {
      std::string text;
      if (!read_text(path, &text)) {
        res.status = 500;
        res.set_content("the page's file " + path + " is missing", "text/plain");
        return;
      }
      // The page's own links carry the token (every request needs it): {{TOKEN}} in the HTML.
      for (std::size_t at = text.find("{{TOKEN}}"); at != std::string::npos; at = text.find("{{TOKEN}}")) {
        text.replace(at, 9, token);
      }
      res.set_content(text, type);
      res.set_header("Cache-Control", "no-store");
      res.set_header("Content-Security-Policy", "default-src 'self'; img-src 'self' data:");
    });
  }
  server->Get("/api/recording", [state](const httplib::Request&, httplib::Response& res) {
    set_reply(res, LabelReply{200, label_recording_json(*state)});
  });
  server->Get("/api/image",
              [state](const httplib::Request& req, httplib::Response& res) { serve_image(state, req, res); });
  server->Get("/api/labels", [state](const httplib::Request&, httplib::Response& res) {
    set_reply(res, label_get_labels(state));
  });
  server->Post("/api/labels", [state](const httplib::Request& req, httplib::Response& res) {
    set_reply(res, label_save(state, req.body));
  });
  server->Post("/api/map", [state](const httplib::Request& req, httplib::Response& res) {
    set_reply(res, label_build_map(state, req.body));
  });
}

bool random_token(std::string* token) {
  std::ifstream in("/dev/urandom", std::ios::binary);
  unsigned char bytes[kLabelTokenBytes];
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof bytes)) return false;
  static const char* hex = "0123456789abcdef";
  token->clear();
  for (unsigned char b : bytes) {
    *token += hex[b >> 4];
    *token += hex[b & 15];
  }
  return true;
}

}  // namespace

int run_label_server(LabelState* state, const std::string& host, int port, const std::string& page_dir,
                     std::FILE* out, std::FILE* err) {
  Guard guard;
  if (!random_token(&guard.token)) {
    std::fprintf(err, "hybridloc-map label: cannot read /dev/urandom for the token\n");
    return 2;
  }
  // SIGINT / SIGTERM are taken by sigwait below, in this thread only (the server's threads block them).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  httplib::Server server;
  server.set_payload_max_length(kLabelMaxBodyBytes);
  server.set_pre_routing_handler([&guard](const httplib::Request& req, httplib::Response& res) {
    return check_request(guard, req, res);
  });
  add_routes(&server, state, page_dir, guard);
  const int bound = port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound <= 0) {
    std::fprintf(err, "hybridloc-map label: cannot listen on %s:%d\n", host.c_str(), port);
    return 2;
  }
  const std::string at = ":" + std::to_string(bound);
  guard.hosts = {host + at, "localhost" + at, "127.0.0.1" + at};
  std::fprintf(out, "http://%s%s/?token=%s\n", host.c_str(), at.c_str(), guard.token.c_str());
  std::fprintf(out, "serving %s (labels %s) until interrupted\n", state->recording_path.c_str(),
               state->labels_path.c_str());
  std::fflush(out);
  std::thread listener([&server] { server.listen_after_bind(); });
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  server.stop();
  listener.join();
  std::fprintf(out, "stopped (signal %d)\n", signal_number);
  return 0;
}

}  // namespace hybridloc::tools
