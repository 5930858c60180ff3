// EMCY, heartbeat and NMT frames: any frame decodes or is refused; what decodes re-encodes to a frame
// that decodes the same; every code has a name.
#include "fuzz_util.h"
#include "hybridloc/hal/canopen.h"

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ByteReader in(data, size);
  while (!in.empty()) {
    const CanFrame f = fuzz::frame_from(in);
    const CobIdInfo info = classify_cob_id(f.id);
    fuzz::require(info.node <= kCanopenMaxNodeId);

    const Result<Emcy> e = decode_emcy(f);
    if (e.ok()) {
      fuzz::require(info.kind == CobKind::kEmcy && e->node == info.node && e->vendor_len <= kEmcyVendorBytes);
      fuzz::require(emcy_code_name(e->code) != nullptr);
      const Result<CanFrame> again =
          emcy_frame(e->node, e->code, e->error_register, Span<const std::uint8_t>(e->vendor, e->vendor_len));
      fuzz::require(again.ok());
      const Result<Emcy> back = decode_emcy(again.value());
      fuzz::require(back.ok() && back->code == e->code && back->error_register == e->error_register);
    }

    const Result<Heartbeat> h = decode_heartbeat(f);
    if (h.ok()) {
      fuzz::require(info.kind == CobKind::kHeartbeat && f.dlc == 1);
      fuzz::require(nmt_state_name(h->state) != nullptr);
      const Result<CanFrame> again = heartbeat_frame(h->node, h->state, h->toggle);
      fuzz::require(again.ok() && again.value() == f);
    }

    const Result<NmtRequest> n = decode_nmt(f);
    if (n.ok()) {
      const Result<CanFrame> again = nmt_frame(n->command, n->node);
      fuzz::require(again.ok() && again.value() == f);
    }
  }
  return 0;
}
