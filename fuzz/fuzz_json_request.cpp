// The command interface's request parser (firmware JsonRequest) and answer writer (JsonWriter),
// properties checked on every input:
//  1. parse never crashes, and a refusal always has a reason and keeps no field;
//  2. an accepted request has at most kRequestMaxFields fields with distinct, non-overflowing,
//     UTF-8 keys and strings, and finite numbers;
//  3. the writer's answer for whatever was accepted (every field written back) is valid UTF-8 and,
//     when it fits a request line, parses again to the same keys, kinds and strings;
//  4. the writer's answer for the raw input bytes as one string is valid UTF-8, whatever they are.
#include <cmath>
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/base/utf8.h"
#include "hybridloc/firmware/json_request.h"
#include "hybridloc/firmware/json_writer.h"

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {

JsonRequest g_request;
JsonRequest g_again;
char g_answer[16384];
char g_raw[2 * kRequestMaxBytes + 1];

bool zero_terminated(const char* s, std::size_t capacity) {
  return std::memchr(s, '\0', capacity) != nullptr;
}

void check_accepted(const JsonRequest& r) {
  fuzz::require(r.size() <= kRequestMaxFields);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const JsonField& f = r.field(k);
    fuzz::require(zero_terminated(f.key, sizeof f.key) && zero_terminated(f.text, sizeof f.text));
    fuzz::require(is_utf8(f.key, std::strlen(f.key)) && is_utf8(f.text, std::strlen(f.text)));
    fuzz::require(r.find(f.key) == &f);  // keys are distinct
    if (f.kind == JsonValueKind::kNumber) fuzz::require(std::isfinite(f.number));
  }
}

void write_back(const JsonRequest& r, JsonWriter& w) {
  w.begin_object();
  for (std::size_t k = 0; k < r.size(); ++k) {
    const JsonField& f = r.field(k);
    w.key(f.key);
    switch (f.kind) {
      case JsonValueKind::kString:
        w.string(f.text);
        break;
      case JsonValueKind::kNumber:
        w.number(f.number, 3);
        break;
      case JsonValueKind::kBool:
        w.boolean(f.boolean);
        break;
      case JsonValueKind::kNull:
        w.null();
        break;
    }
  }
  w.end_object();
}

void check_round_trip(const JsonRequest& r) {
  JsonWriter w{Span<char>(g_answer)};
  write_back(r, w);
  fuzz::require(!w.overflowed());
  fuzz::require(is_utf8(w.c_str(), w.size()));
  if (w.size() > kRequestMaxBytes) return;
  fuzz::require(g_again.parse(Span<const char>(w.c_str(), w.size())) == Status::kOk);
  fuzz::require(g_again.size() == r.size());
  for (std::size_t k = 0; k < r.size(); ++k) {
    const JsonField& a = r.field(k);
    const JsonField* b = g_again.find(a.key);
    fuzz::require(b != nullptr);
    if (a.kind == JsonValueKind::kString) {
      fuzz::require(b->kind == JsonValueKind::kString && std::strcmp(a.text, b->text) == 0);
    } else if (a.kind != JsonValueKind::kNumber) {  // numbers: written with 3 decimals, or null
      fuzz::require(b->kind == a.kind && b->boolean == a.boolean);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Span<const char> line(reinterpret_cast<const char*>(data), size);
  if (g_request.parse(line) == Status::kOk) {
    check_accepted(g_request);
    check_round_trip(g_request);
  } else {
    fuzz::require(g_request.reason() != nullptr && g_request.reason()[0] != '\0');
    fuzz::require(g_request.size() == 0);
  }
  // Any bytes as one string value (a zero ends it early, as it would in the service).
  const std::size_t n = size < kRequestMaxBytes ? size : kRequestMaxBytes;
  std::memcpy(g_raw, data, n);
  g_raw[n] = '\0';
  JsonWriter w{Span<char>(g_answer)};
  w.begin_object();
  w.field("error", g_raw);
  w.end_object();
  fuzz::require(!w.overflowed() && is_utf8(w.c_str(), w.size()));
  return 0;
}
