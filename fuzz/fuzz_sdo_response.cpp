// Expedited SDO: any frame decodes (as a response or a request) or is refused; a decoded value
// re-encodes to a frame that decodes to the same value; the SdoClient driven by arbitrary frames and
// time never leaves its states, finishes within its attempts, and reports consistent results.
#include "fuzz_util.h"
#include "hybridloc/hal/canopen.h"
#include "hybridloc/hal/canopen_sdo.h"
#include "hybridloc/hal/canopen_sdo_client.h"

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

namespace {

constexpr std::uint8_t kNode = 5;

void check_decoders(const CanFrame& f) {
  const Result<SdoResponse> r = decode_sdo_response(f, kNode);
  if (r.ok()) {
    fuzz::require(f.id == sdo_tx_cob_id(kNode) && f.dlc >= 4);
    if (r->kind == SdoResponseKind::kUploadData) {
      fuzz::require(r->size_bytes >= 1 && r->size_bytes <= 4);
      fuzz::require(r->size_bytes == 4 || (r->value >> (8 * r->size_bytes)) == 0);
      const Result<CanFrame> again = sdo_upload_response(kNode, r->address, r->value, r->size_bytes);
      fuzz::require(again.ok());
      const Result<SdoResponse> back = decode_sdo_response(again.value(), kNode);
      fuzz::require(back.ok() && back->value == r->value && back->size_bytes == r->size_bytes &&
                    sdo_matches(back.value(), r->address));
    } else if (r->kind == SdoResponseKind::kAbort) {
      fuzz::require(f.dlc == 8 && sdo_abort_text(r->abort_code) != nullptr);
    }
  }
  const Result<SdoRequest> q = decode_sdo_request(f, kNode);
  if (q.ok() && q->kind == SdoRequestKind::kDownload) {
    const Result<CanFrame> again = sdo_download_request(kNode, q->address, q->value, q->size_bytes);
    fuzz::require(again.ok());
    const Result<SdoRequest> back = decode_sdo_request(again.value(), kNode);
    fuzz::require(back.ok() && back->value == q->value && back->size_bytes == q->size_bytes);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ByteReader in(data, size);
  const std::uint8_t retries = in.u8() % 3;
  const std::uint32_t timeout_ms = 1u + in.u8();
  SdoClient client(kNode, timeout_ms, retries);
  std::uint32_t requests_taken = 0;
  while (!in.empty()) {
    const std::uint8_t op = in.u8() % 5;
    if (op == 0) {
      const SdoAddress a{in.u16(), in.u8()};
      const bool was_busy = client.busy();
      const bool upload = (in.u8() & 1) != 0;
      Status s = Status::kOk;
      if (upload) {
        s = client.start_upload(a);
      } else {
        const std::uint32_t value = in.u32();
        const std::uint8_t size_bytes = static_cast<std::uint8_t>(1 + in.u8() % 4);
        s = client.start_download(a, value, size_bytes);
      }
      fuzz::require((s == Status::kOk) != was_busy);
      if (s == Status::kOk) requests_taken = 0;
    } else if (op == 1) {
      CanFrame out;
      if (client.take_frame(out)) {
        fuzz::require(out.id == sdo_rx_cob_id(kNode) && out.dlc == 8);
        if (out.data[0] != kSdoAbort) ++requests_taken;
        fuzz::require(requests_taken <= 1u + retries);
      }
    } else if (op == 2) {
      client.on_time_passed(in.u16() % 1000);
    } else {
      CanFrame f = fuzz::frame_from(in);
      if (op == 3) f.id = sdo_tx_cob_id(kNode);  // mostly frames from our server
      check_decoders(f);
      client.on_frame(f);
    }
    const SdoClientState st = client.state();
    fuzz::require(st <= SdoClientState::kFailed);
    if (st == SdoClientState::kDone) fuzz::require(client.status() == Status::kOk);
    if (st == SdoClientState::kAborted) fuzz::require(client.status() == Status::kDeviceFault);
    if (st == SdoClientState::kTimedOut) fuzz::require(client.status() == Status::kTimeout);
  }
  return 0;
}
