// 16-byte struct can_frame records: a record decodes or is refused; a decoded frame encodes to a
// record that decodes to the same frame, formats as candump text that parses back, and an error
// frame always decodes its classes.
#include "fuzz_util.h"
#include "hybridloc/hal/can_error.h"
#include "hybridloc/hal/candump.h"

using namespace hybridloc;
using namespace hybridloc::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Result<CanFrame> f = decode_can_record(Span<const std::uint8_t>(data, size));
  if (size != kCanRecordBytes) {
    fuzz::require(!f.ok());
    return 0;
  }
  if (!f.ok()) return 0;
  fuzz::require(validate_can_frame(f.value()) == Status::kOk);
  std::uint8_t rec[kCanRecordBytes];
  fuzz::require(encode_can_record(f.value(), rec) == Status::kOk);
  const Result<CanFrame> back = decode_can_record(rec);
  fuzz::require(back.ok() && back.value() == f.value());

  char text[kCandumpLineCapacity];
  const Result<std::size_t> n = format_can_frame_text(f.value(), text);
  fuzz::require(n.ok());
  const Result<CanFrame> parsed = parse_can_frame_text(Span<const char>(text, n.value()));
  fuzz::require(parsed.ok() && parsed.value() == f.value());

  const Result<CanErrorInfo> e = decode_can_error(f.value());
  fuzz::require(e.ok() == f->error);
  if (e.ok()) fuzz::require(e->bus_off == ((f->id & kCanErrClassBusOff) != 0));
  return 0;
}
