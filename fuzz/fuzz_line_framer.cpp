// libFuzzer target: the command channel's line framing (firmware/app/line_framer.h). The input is
// the line limit, chunk sizes and a byte stream; the framer, fed the stream in those chunks, must
// give exactly the lines and too-long refusals that framing the whole stream at once gives (a line
// without its "\n" or "\r\n" is at most the limit), never read or write outside its buffer, and
// always have room once its whole lines are taken.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_util.h"
#include "line_framer.h"

using hybridloc::firmware::LineFramer;
using hybridloc::fuzz::require;

namespace {

constexpr std::size_t kMaxLimit = 1024;
constexpr std::size_t kMaxInput = 1 << 16;
char g_buffer[2 * (kMaxLimit + 2)];

// The reference: the next item of `data` from `*at`, framed as a whole. 'L' (line at *line,
// *size), 'T' (too long) or 0 at the end.
char reference_next(const std::uint8_t* data, std::size_t n, std::size_t* at, std::size_t limit,
                    const std::uint8_t** line, std::size_t* size) {
  if (*at >= n) return 0;
  const std::size_t start = *at;
  std::size_t end = start;
  while (end < n && data[end] != '\n') ++end;
  *at = end < n ? end + 1 : n;
  std::size_t content = end;
  if (content > start && data[content - 1] == '\r') --content;
  *line = data + start;
  *size = content - start;
  return *size > limit ? 'T' : 'L';
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hybridloc::fuzz::ByteReader in(data, size);
  const std::uint8_t l = in.u8();
  const std::size_t limit = (l & 1u) != 0 ? kMaxLimit : 1u + l % 40u;
  std::uint8_t chunks[8];
  for (std::uint8_t& c : chunks) c = in.u8();
  std::size_t n = 0;
  const std::uint8_t* stream = in.take(kMaxInput, &n);
  LineFramer f(g_buffer, 2 * (limit + 2), limit);
  std::size_t fed = 0, ref_at = 0, k = 0;
  for (;;) {
    const char* line = nullptr;
    std::size_t got = 0;
    const LineFramer::Next next = f.next(&line, &got);
    if (next == LineFramer::Next::kNeedMore) {
      require(!f.finished());
      if (fed == n) {
        f.finish();
        continue;
      }
      std::size_t room = 0;
      char* dst = f.space(&room);
      require(room > 0 && dst >= g_buffer && dst + room <= g_buffer + 2 * (limit + 2));
      std::size_t want = 1u + chunks[k++ % 8] * 9u;
      if (want > room) want = room;
      if (want > n - fed) want = n - fed;
      std::memcpy(dst, stream + fed, want);
      f.commit(want);
      fed += want;
      continue;
    }
    const std::uint8_t* ref_line = nullptr;
    std::size_t ref_size = 0;
    const char ref = reference_next(stream, n, &ref_at, limit, &ref_line, &ref_size);
    if (next == LineFramer::Next::kEnd) {
      require(ref == 0 && fed == n);
      return 0;
    }
    require(ref == (next == LineFramer::Next::kLine ? 'L' : 'T'));
    if (ref == 'L') require(got == ref_size && (got == 0 || std::memcmp(line, ref_line, got) == 0));
  }
}
