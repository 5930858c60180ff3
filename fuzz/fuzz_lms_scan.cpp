// LMS2xx scan replies: arbitrary telegrams, and arbitrary 0xB0 payloads wrapped in a valid telegram
// (so the CRC does not hide the decoder), decode or are refused; a decoded scan has consistent
// values and re-encodes to the same bytes.
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/hal/lms2xx.h"
#include "hybridloc/hal/lms2xx_scan.h"

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::lms2xx;

namespace {

Scan g_scan;
std::uint8_t g_telegram[kLmsMaxTelegramBytes];
std::uint8_t g_again[kLmsMaxTelegramBytes];
std::uint16_t g_words[kLmsMaxScanValues];

void check_reply(const Reply& reply) {
  (void)decode_variant_reply(reply);
  (void)decode_mode_change_reply(reply);
  if (decode_scan(reply, g_scan) != Status::kOk) return;
  fuzz::require(g_scan.count >= 1 && g_scan.count <= kLmsMaxScanValues);
  fuzz::require(reply.data.size() == 2u + 2u * g_scan.count);
  for (std::uint16_t i = 0; i < g_scan.count; ++i) {
    const ScanValue& v = g_scan.values[i];
    fuzz::require(v.flags <= 7);
    if (v.code == RangeCode::kValid) {
      fuzz::require((v.raw & kRangeMask) <= kMaxValidRangeCode);
      fuzz::require(v.range_mm <= 10u * kMaxValidRangeCode);
    } else {
      fuzz::require(v.range_mm == 0 && (v.raw & kRangeMask) > kMaxValidRangeCode);
    }
    g_words[i] = v.raw;
  }
  // Re-encode when the count word carries no extra bits (they are kept but not re-sent).
  if (g_scan.info_bits == 0) {
    const Result<std::size_t> n = encode_scan_reply(
        g_scan.unit, Span<const std::uint16_t>(g_words, g_scan.count), g_scan.status.raw, g_again);
    fuzz::require(n.ok());
    fuzz::require(std::memcmp(g_again + 5, reply.data.data(), reply.data.size()) == 0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Span<const std::uint8_t> in(data, size);
  const Result<Telegram> t = decode_telegram(in);
  if (t.ok()) {
    const Result<Reply> r = split_reply(t.value());
    if (r.ok()) check_reply(r.value());
    (void)decode_request(t.value());
  }
  if (size >= 1 && size <= kLmsMaxLengthField - 1) {
    // data[0] is the status byte, the rest the payload of a 0xB0 reply.
    const Result<std::size_t> n = encode_reply(kReplyScan, in.subspan(1, size - 1), data[0], g_telegram);
    fuzz::require(n.ok());
    const Result<Telegram> wrapped = decode_telegram(Span<const std::uint8_t>(g_telegram, n.value()));
    fuzz::require(wrapped.ok());
    const Result<Reply> r = split_reply(wrapped.value());
    fuzz::require(r.ok() && r->status.raw == data[0]);
    check_reply(r.value());
  }
  return 0;
}
