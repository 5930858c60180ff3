// candump text: any line either fails to parse or parses to a record whose formatted text parses back
// to the same record.
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/hal/candump.h"

using namespace hybridloc;
using namespace hybridloc::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Span<const char> text(reinterpret_cast<const char*>(data), size);

  const Result<CandumpRecord> r = parse_candump_line(text);
  if (r.ok()) {
    fuzz::require(validate_can_frame(r->frame) == Status::kOk);
    char line[kCandumpLineCapacity];
    const Result<std::size_t> n = format_candump_line(r.value(), line);
    fuzz::require(n.ok() && n.value() == std::strlen(line));
    const Result<CandumpRecord> back = parse_candump_line(Span<const char>(line, n.value()));
    fuzz::require(back.ok());
    fuzz::require(back->stamp_us == r->stamp_us);
    fuzz::require(std::strcmp(back->iface, r->iface) == 0);
    fuzz::require(back->frame == r->frame);
  }

  const Result<CanFrame> f = parse_can_frame_text(text);
  if (f.ok()) {
    char out[kCandumpLineCapacity];
    const Result<std::size_t> n = format_can_frame_text(f.value(), out);
    fuzz::require(n.ok());
    const Result<CanFrame> back = parse_can_frame_text(Span<const char>(out, n.value()));
    fuzz::require(back.ok() && back.value() == f.value());
  }
  return 0;
}
