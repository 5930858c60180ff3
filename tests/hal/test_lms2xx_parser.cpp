#include "hybridloc/hal/lms2xx_parser.h"

#include <cstring>

#include "hybridloc/hal/lms2xx_scan.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::lms2xx;

namespace {

constexpr std::size_t kMaxEvents = 64;
constexpr std::size_t kStreamBytes = 8192;

// What a parser emitted: kinds, commands, data sizes, offsets.
struct Log {
  EventKind kind[kMaxEvents];
  std::uint8_t command[kMaxEvents];
  std::size_t data_size[kMaxEvents];
  std::uint64_t offset[kMaxEvents];
  std::size_t count = 0;

  void add(const Event& e) {
    if (count >= kMaxEvents) return;
    kind[count] = e.kind;
    command[count] = e.telegram.command;
    data_size[count] = e.telegram.data.size();
    offset[count] = e.stream_offset;
    ++count;
  }
};

// A byte stream under construction.
struct Stream {
  std::uint8_t bytes[kStreamBytes];
  std::size_t size = 0;

  void put(std::uint8_t b) { bytes[size++] = b; }
  void put(const std::uint8_t* p, std::size_t n) {
    std::memcpy(bytes + size, p, n);
    size += n;
  }
  // Appends a reply telegram with `data_len` data bytes; returns its offset.
  std::size_t reply(std::uint8_t command, std::size_t data_len, std::uint8_t fill = 0x11) {
    std::uint8_t data[kLmsMaxLengthField];
    std::memset(data, fill, sizeof data);
    const std::size_t at = size;
    size += encode_reply(command, Span<const std::uint8_t>(data, data_len), 0x00,
                         Span<std::uint8_t>(bytes + size, kStreamBytes - size))
                .value();
    return at;
  }
};

Stream g_stream;
Log g_log;
StreamParser g_parser;

void feed_in_chunks(StreamParser& p, const std::uint8_t* bytes, std::size_t n, std::size_t chunk, Log& log) {
  for (std::size_t at = 0; at < n; at += chunk) {
    Span<const std::uint8_t> in(bytes + at, chunk < n - at ? chunk : n - at);
    for (;;) {
      const Step s = p.feed(in);
      in = in.subspan(s.consumed, in.size());
      if (!s.event) break;
      log.add(s.event);
    }
  }
}

void drain(StreamParser& p, Log& log) {
  p.end_of_burst();
  for (Step s = p.feed({}); s.event; s = p.feed({})) log.add(s.event);
}

}  // namespace

TEST_GROUP(Lms2xxParser){void setup() override{g_stream = Stream();
g_log = Log();
g_parser.reset();
}
}
;

TEST(Lms2xxParser, TelegramFedOneByteAtATime) {
  g_stream.reply(kReplyStatus, 20);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 1, g_log);
  LONGS_EQUAL(1, g_log.count);
  CHECK(g_log.kind[0] == EventKind::kTelegram);
  LONGS_EQUAL(kReplyStatus, g_log.command[0]);
  LONGS_EQUAL(21, g_log.data_size[0]);  // data + status byte
  LONGS_EQUAL(1, g_parser.counters().telegrams);
  LONGS_EQUAL(0, g_parser.counters().garbage_bytes);
  LONGS_EQUAL(0, g_parser.buffered_bytes());
}

TEST(Lms2xxParser, AckAndNakBytesAreEvents) {
  g_stream.put(kAckByte);
  g_stream.reply(kReplyStatus, 4);
  g_stream.put(kNakByte);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 64, g_log);
  LONGS_EQUAL(3, g_log.count);
  CHECK(g_log.kind[0] == EventKind::kAck);
  CHECK(g_log.kind[1] == EventKind::kTelegram);
  LONGS_EQUAL(1, g_log.offset[1]);
  CHECK(g_log.kind[2] == EventKind::kNak);
  LONGS_EQUAL(1, g_parser.counters().acks);
  LONGS_EQUAL(1, g_parser.counters().naks);
}

TEST(Lms2xxParser, GarbageBeforeAndBetweenIsSkippedAndCounted) {
  const std::uint8_t junk1[] = {0xFF, 0x00, 0x02, 0x12, 0x80, 0x02};
  const std::uint8_t junk2[] = {0xAA, 0x02, 0x80};  // a false start right before the next telegram
  g_stream.put(junk1, sizeof junk1);
  const std::size_t t1 = g_stream.reply(kReplyVariant, 5);
  g_stream.put(junk2, sizeof junk2);
  const std::size_t t2 = g_stream.reply(kReplyScan, 30);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 7, g_log);
  LONGS_EQUAL(2, g_log.count);
  LONGS_EQUAL(t1, g_log.offset[0]);
  LONGS_EQUAL(kReplyVariant, g_log.command[0]);
  LONGS_EQUAL(t2, g_log.offset[1]);
  LONGS_EQUAL(kReplyScan, g_log.command[1]);
  LONGS_EQUAL(sizeof junk1 + sizeof junk2, g_parser.counters().garbage_bytes);
}

TEST(Lms2xxParser, BadCrcIsCountedAndTheNextGoodTelegramKept) {
  const std::size_t bad = g_stream.reply(kReplyStatus, 10);
  g_stream.bytes[bad + 8] ^= 0x01;  // corrupt one data byte
  const std::size_t good = g_stream.reply(kReplyStatus, 10, 0x22);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 3, g_log);
  LONGS_EQUAL(1, g_log.count);
  LONGS_EQUAL(good, g_log.offset[0]);
  LONGS_EQUAL(1, g_parser.counters().crc_errors);
  LONGS_EQUAL(good - bad, g_parser.counters().garbage_bytes);
}

TEST(Lms2xxParser, TruncatedTelegramInAStreamIsFollowedByTheGoodOnes) {
  const std::size_t cut = g_stream.reply(kReplyScan, 724);  // a 361-value scan, 732 bytes
  g_stream.size = cut + 100;                                // only its first 100 bytes arrive
  const std::size_t a = g_stream.reply(kReplyStatus, 8);
  const std::size_t b = g_stream.reply(kReplyScan, 724);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 32, g_log);
  LONGS_EQUAL(2, g_log.count);
  LONGS_EQUAL(a, g_log.offset[0]);
  LONGS_EQUAL(b, g_log.offset[1]);
  LONGS_EQUAL(726, g_log.data_size[1] + 1);
  LONGS_EQUAL(1, g_parser.counters().crc_errors);
}

TEST(Lms2xxParser, TruncatedTelegramThenAGoodOneBeforeTheLineGoesQuiet) {
  const std::size_t cut = g_stream.reply(kReplyScan, 724);
  g_stream.size = cut + 100;
  const std::size_t a = g_stream.reply(kReplyVariant, 5);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 1000, g_log);
  LONGS_EQUAL(0, g_log.count);  // still inside the truncated telegram's length
  drain(g_parser, g_log);
  LONGS_EQUAL(1, g_log.count);
  LONGS_EQUAL(a, g_log.offset[0]);
  LONGS_EQUAL(kReplyVariant, g_log.command[0]);
  LONGS_EQUAL(1, g_parser.counters().truncated);
  LONGS_EQUAL(0, g_parser.buffered_bytes());
}

TEST(Lms2xxParser, OversizedLengthFieldIsRejectedAtOnce) {
  const std::uint8_t oversized[] = {0x02, 0x80, 0x2D, 0x03};  // 813
  g_stream.put(oversized, sizeof oversized);
  const std::size_t good = g_stream.reply(kReplyStatus, 2);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 1, g_log);
  LONGS_EQUAL(1, g_log.count);
  LONGS_EQUAL(good, g_log.offset[0]);
  LONGS_EQUAL(1, g_parser.counters().bad_length);
}

TEST(Lms2xxParser, LongestTelegramIsAccepted) {
  g_stream.reply(kReplyScan, kLmsMaxLengthField - 2);
  LONGS_EQUAL(kLmsMaxTelegramBytes, g_stream.size);
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 5, g_log);
  LONGS_EQUAL(1, g_log.count);
}

TEST(Lms2xxParser, ScannerSideParsesRequestsAndIgnoresReplies) {
  StreamParser p(Direction::kToScanner);
  Request r;
  r.kind = RequestKind::kRequestScan;
  g_stream.put(kAckByte);  // not an event on this side
  g_stream.size += encode_request(r, Span<std::uint8_t>(g_stream.bytes + g_stream.size, 64)).value();
  g_stream.reply(kReplyStatus, 4);  // from 0x80: not for the scanner
  r.kind = RequestKind::kReset;
  g_stream.size += encode_request(r, Span<std::uint8_t>(g_stream.bytes + g_stream.size, 64)).value();
  feed_in_chunks(p, g_stream.bytes, g_stream.size, 2, g_log);
  LONGS_EQUAL(2, g_log.count);
  LONGS_EQUAL(kCmdRequestScan, g_log.command[0]);
  LONGS_EQUAL(kCmdReset, g_log.command[1]);
  LONGS_EQUAL(0, p.counters().acks);
}

TEST(Lms2xxParser, ScanSplitInChunksDecodes) {
  static std::uint16_t words[361];
  static Scan scan;
  for (std::uint16_t i = 0; i < 361; ++i) words[i] = static_cast<std::uint16_t>(1000 + i);
  g_stream.size =
      encode_scan_reply(RangeUnit::kMillimetre, words, 0x00, Span<std::uint8_t>(g_stream.bytes, kStreamBytes))
          .value();
  LONGS_EQUAL(732, g_stream.size);
  std::size_t at = 0;
  std::size_t chunk = 1;
  bool decoded = false;
  while (at < g_stream.size) {
    const std::size_t n = chunk < g_stream.size - at ? chunk : g_stream.size - at;
    const Step s = g_parser.feed(Span<const std::uint8_t>(g_stream.bytes + at, n));
    at += s.consumed;
    if (s.event.kind == EventKind::kTelegram) {
      const Result<Reply> r = split_reply(s.event.telegram);
      CHECK(r.ok());
      CHECK(decode_scan(r.value(), scan) == Status::kOk);
      decoded = true;
    }
    chunk = chunk * 3 % 97 + 1;
  }
  CHECK(decoded);
  LONGS_EQUAL(361, scan.count);
  LONGS_EQUAL(1360, scan.values[360].range_mm);
}

TEST(Lms2xxParser, FalseStartsMadeOfHeaderBytesLoseNothing) {
  // Garbage that looks like headers: STX and address bytes, plausible lengths.
  const std::uint8_t tricky[] = {0x02, 0x02, 0x80, 0x02, 0x80, 0x05, 0x00, 0xB1, 0x02};
  std::size_t offsets[6];
  for (int i = 0; i < 6; ++i) {
    g_stream.put(tricky, sizeof tricky);
    offsets[i] = g_stream.reply(static_cast<std::uint8_t>(0xB0 + i), static_cast<std::size_t>(3 * i));
  }
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 11, g_log);
  drain(g_parser, g_log);
  LONGS_EQUAL(6, g_log.count);
  for (int i = 0; i < 6; ++i) LONGS_EQUAL(offsets[i], g_log.offset[i]);
}

TEST(Lms2xxParser, ParsingAllocatesNothing) {
  for (int i = 0; i < 5; ++i) {
    g_stream.put(0x55);
    g_stream.reply(kReplyScan, 100);
  }
  test::HeapGuard guard;
  feed_in_chunks(g_parser, g_stream.bytes, g_stream.size, 13, g_log);
  drain(g_parser, g_log);
  LONGS_EQUAL(0, guard.stop());
  LONGS_EQUAL(5, g_log.count);
}
