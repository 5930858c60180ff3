// LMS2xx stream parser, properties checked on every input:
//  1. chunking does not matter: the input fed in fuzz-chosen chunks and byte by byte gives the same
//     events at the same stream offsets;
//  2. every telegram event is a CRC-valid telegram found at its offset in the input;
//  3. nothing is lost or counted twice: telegram bytes + ACKs + NAKs + garbage bytes = all bytes;
//  4. a valid telegram appended after arbitrary bytes is found at its offset after end_of_burst(),
//     unless another valid telegram emitted overlaps it (the bytes before it then legitimately
//     formed a telegram).
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/hal/lms2xx.h"
#include "hybridloc/hal/lms2xx_parser.h"

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::lms2xx;

namespace {

constexpr std::size_t kMaxInput = 8192;
constexpr std::size_t kMaxEvents = 4096;

struct Record {
  EventKind kind;
  std::uint64_t offset;
  std::size_t bytes;  // whole telegram size, or 1 for ACK / NAK
};

struct Log {
  Record r[kMaxEvents];
  std::size_t n = 0;
};

std::uint8_t g_stream[kMaxInput + kLmsMaxTelegramBytes];
std::size_t g_stream_size = 0;
Log g_a;
Log g_b;
StreamParser g_pa;
StreamParser g_pb;

void note(const Event& e, Log& log) {
  Record rec{e.kind, e.stream_offset, 1};
  if (e.kind == EventKind::kTelegram) {
    rec.bytes = kLmsHeaderBytes + 1 + e.telegram.data.size() + kLmsCrcBytes;
    fuzz::require(rec.offset + rec.bytes <= g_stream_size);
    const std::uint8_t* at = g_stream + rec.offset;
    const Result<Telegram> t = decode_telegram(Span<const std::uint8_t>(at, rec.bytes));
    fuzz::require(t.ok() && t->address == kAddressFromScanner && t->command == e.telegram.command);
    fuzz::require(std::memcmp(t->data.data(), e.telegram.data.data(), e.telegram.data.size()) == 0);
  } else {
    const std::uint8_t b = g_stream[rec.offset];
    fuzz::require(b == (e.kind == EventKind::kAck ? kAckByte : kNakByte));
  }
  if (log.n < kMaxEvents) log.r[log.n++] = rec;
}

void run(StreamParser& p, Span<const std::uint8_t> in, Log& log) {
  for (;;) {
    const Step s = p.feed(in);
    fuzz::require(s.consumed <= in.size());
    in = in.subspan(s.consumed, in.size());
    if (!s.event) {
      fuzz::require(in.empty());
      return;
    }
    note(s.event, log);
  }
}

void drain(StreamParser& p, Log& log) {
  p.end_of_burst();
  run(p, Span<const std::uint8_t>(), log);
  fuzz::require(p.buffered_bytes() == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2 || size > kMaxInput) return 0;
  // First byte: chunk pattern; second: length of the appended telegram's data.
  const std::uint8_t chunk_seed = data[0];
  const std::size_t tail_len = data[1] % 32;
  data += 2;
  size -= 2;
  std::memcpy(g_stream, data, size);
  std::uint8_t tail_data[32];
  for (std::size_t i = 0; i < tail_len; ++i) tail_data[i] = static_cast<std::uint8_t>(chunk_seed + 7 * i);
  const Result<std::size_t> tail =
      encode_reply(kReplyStatus, Span<const std::uint8_t>(tail_data, tail_len), 0x00,
                   Span<std::uint8_t>(g_stream + size, kLmsMaxTelegramBytes));
  fuzz::require(tail.ok());
  g_stream_size = size + tail.value();

  g_pa.reset();
  g_pb.reset();
  g_a.n = 0;
  g_b.n = 0;
  std::size_t at = 0;
  std::size_t chunk = 1 + chunk_seed % 64;
  while (at < g_stream_size) {
    const std::size_t n = chunk < g_stream_size - at ? chunk : g_stream_size - at;
    run(g_pa, Span<const std::uint8_t>(g_stream + at, n), g_a);
    at += n;
    chunk = (chunk * 5 + chunk_seed) % 97 + 1;
  }
  drain(g_pa, g_a);
  for (std::size_t i = 0; i < g_stream_size; ++i) run(g_pb, Span<const std::uint8_t>(g_stream + i, 1), g_b);
  drain(g_pb, g_b);

  // 1. chunking invariance
  fuzz::require(g_a.n == g_b.n);
  for (std::size_t i = 0; i < g_a.n; ++i) {
    fuzz::require(g_a.r[i].kind == g_b.r[i].kind && g_a.r[i].offset == g_b.r[i].offset &&
                  g_a.r[i].bytes == g_b.r[i].bytes);
  }
  // 3. accounting
  const ParserCounters& c = g_pa.counters();
  std::uint64_t telegram_bytes = 0;
  for (std::size_t i = 0; i < g_a.n; ++i) {
    if (g_a.r[i].kind == EventKind::kTelegram) telegram_bytes += g_a.r[i].bytes;
  }
  if (g_a.n < kMaxEvents) {
    fuzz::require(telegram_bytes + c.acks + c.naks + c.garbage_bytes == g_stream_size);
    fuzz::require(c.telegrams + c.acks + c.naks == g_a.n);
  }
  // 4. the appended telegram
  bool found = false;
  bool overlapped = false;
  for (std::size_t i = 0; i < g_a.n; ++i) {
    const Record& r = g_a.r[i];
    if (r.kind != EventKind::kTelegram) continue;
    if (r.offset == size && r.bytes == tail.value()) found = true;
    if (r.offset != size && r.offset < g_stream_size && r.offset + r.bytes > size) overlapped = true;
  }
  fuzz::require(found || overlapped || g_a.n >= kMaxEvents);
  return 0;
}
