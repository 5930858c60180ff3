// A test reader of the MCAP files our writer makes (docs/recording-format.md, "The writer"): walks the
// records from the leading magic, checks that each record's length stays inside the file, the data
// section CRC (DataEnd), the summary CRC and offsets (Footer) and the trailing magic, and counts the
// messages per topic (from the Channel records). A file cut inside a record (kill -9) is walked up to
// its last whole record: `cut` says so and `complete_bytes` where the whole records end.
// Header-only; host test suites only. Include before CppUTest's header.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "hybridloc/algo/crc32.h"
#include "hybridloc/base/span.h"

namespace hybridloc::test {

struct McapWalk {
  std::string error;                 // a malformed file (not a cut): what is wrong
  bool cut = false;                  // the file ends inside a record (or inside the trailing magic)
  std::uint64_t complete_bytes = 0;  // where the last whole record ends
  bool data_end = false;
  bool footer = false;
  bool trailing_magic = false;
  std::uint64_t messages = 0;
  std::uint64_t statistics_messages = 0;
  std::map<std::string, std::uint64_t> topic_counts;  // every channel's topic, 0 when it has none
  std::uint64_t last_log_time_ns = 0;
  bool log_times_ordered = true;  // each message's log time >= the one before
  std::uint64_t count(const std::string& topic) const {
    const auto it = topic_counts.find(topic);
    return it == topic_counts.end() ? 0 : it->second;
  }
  // Complete: footer, summary and trailing magic, no error.
  bool complete() const { return error.empty() && !cut && footer && trailing_magic; }
};

namespace mcap_walk_detail {
inline std::uint64_t u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline std::uint16_t u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t crc(const std::uint8_t* p, std::size_t n) {
  return algo::crc32_ieee(Span<const std::uint8_t>(p, n));
}
constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
}  // namespace mcap_walk_detail

// One record's content at `c` (length `n`) into the walk; false with w->error on a malformed one.
inline bool mcap_walk_record(const std::uint8_t* file, std::size_t at, std::uint8_t op, const std::uint8_t* c,
                             std::uint64_t n, std::uint64_t* summary_start,
                             std::map<std::uint16_t, std::string>* topics, McapWalk* w) {
  using namespace mcap_walk_detail;
  if (op == 0x04) {  // Channel: id u16, schema id u16, topic string, ...
    if (n < 8 || 8 + u32(c + 4) > n) {
      w->error = "channel record at " + std::to_string(at);
      return false;
    }
    const std::string topic(reinterpret_cast<const char*>(c + 8), u32(c + 4));
    (*topics)[u16(c)] = topic;
    w->topic_counts[topic] += 0;
  } else if (op == 0x05) {  // Message: channel u16, sequence u32, log time u64, publish time u64, data
    if (n < 22 || topics->count(u16(c)) == 0) {
      w->error = "message record at " + std::to_string(at);
      return false;
    }
    ++w->messages;
    ++w->topic_counts[(*topics)[u16(c)]];
    const std::uint64_t log_ns = u64(c + 6);
    if (log_ns < w->last_log_time_ns) w->log_times_ordered = false;
    w->last_log_time_ns = log_ns;
  } else if (op == 0x0F) {  // DataEnd
    if (n != 4 || u32(c) != crc(file, at)) {
      w->error = "data section CRC";
      return false;
    }
    w->data_end = true;
    *summary_start = at + 9 + n;
  } else if (op == 0x0B && n >= 8) {
    w->statistics_messages = u64(c);
  } else if (op == 0x02) {  // Footer: summary start, summary offset start, summary CRC
    if (n != 20 || u64(c) != *summary_start ||
        u32(c + 16) != crc(file + *summary_start, at + 9 + 16 - *summary_start)) {
      w->error = "footer";
      return false;
    }
    w->footer = true;
  }
  return true;
}

inline McapWalk walk_mcap(const std::vector<std::uint8_t>& bytes) {
  using namespace mcap_walk_detail;
  McapWalk w;
  const std::uint8_t* file = bytes.data();
  const std::size_t size = bytes.size();
  if (size < 8 || std::memcmp(file, kMagic, 8) != 0) {
    w.error = "leading magic";
    return w;
  }
  std::map<std::uint16_t, std::string> topics;
  std::uint64_t summary_start = 0;
  std::size_t at = 8;
  w.complete_bytes = at;
  while (!w.footer) {
    if (at == size) break;
    if (size - at < 9 || u64(file + at + 1) > size - at - 9) {
      w.cut = true;  // the last record is not whole
      return w;
    }
    const std::uint64_t n = u64(file + at + 1);
    if (!mcap_walk_record(file, at, file[at], file + at + 9, n, &summary_start, &topics, &w)) return w;
    at += 9 + static_cast<std::size_t>(n);
    w.complete_bytes = at;
  }
  if (!w.footer) return w;  // ends at a record boundary, the summary missing
  w.trailing_magic = size - at == 8 && std::memcmp(file + at, kMagic, 8) == 0;
  if (!w.trailing_magic) w.cut = size - at < 8;
  if (!w.trailing_magic && !w.cut) w.error = "trailing magic";
  return w;
}

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace hybridloc::test
