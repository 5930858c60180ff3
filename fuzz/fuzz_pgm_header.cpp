// PGM (P5) headers of recorded camera frames: arbitrary bytes parse or are refused
// with a reason; a parsed header is consistent and re-encodes to a header that
// parses to the same size.
#include "fuzz_util.h"
#include "hybridloc/hal/image.h"

using namespace hybridloc;
using namespace hybridloc::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PgmHeader h;
  const char* message = nullptr;
  const Status s = parse_pgm_header(Span<const std::uint8_t>(data, size), &h, &message);
  if (s != Status::kOk) {
    fuzz::require(message != nullptr && message[0] != '\0');
    return 0;
  }
  fuzz::require(h.width_px > 0 && h.height_px > 0 && h.maxval >= 1 && h.maxval <= 255);
  fuzz::require(h.data_offset > 0 && h.data_offset <= size);
  char out[64];
  std::size_t n = 0;
  if (encode_pgm_header(h.width_px, h.height_px, Span<char>(out, sizeof out), &n) == Status::kOk) {
    PgmHeader again;
    fuzz::require(parse_pgm_header(Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(out), n),
                                   &again, nullptr) == Status::kOk);
    fuzz::require(again.width_px == h.width_px && again.height_px == h.height_px && again.data_offset == n);
  }
  return 0;
}
