#include "hybridloc/hal/canopen_sdo_client.h"

#include "hybridloc/hal/canopen.h"

namespace hybridloc::hal::canopen {

SdoClient::SdoClient(std::uint8_t node, std::uint32_t timeout_ms, std::uint8_t retries)
    : node_(node), timeout_ms_(timeout_ms), retries_(retries) {}

Status SdoClient::start_upload(SdoAddress address) {
  return start(address, true, 0, 0);
}

Status SdoClient::start_download(SdoAddress address, std::uint32_t value, std::uint8_t size_bytes) {
  return start(address, false, value, size_bytes);
}

Status SdoClient::start(SdoAddress address, bool upload, std::uint32_t value, std::uint8_t size_bytes) {
  if (state_ == SdoClientState::kBusy || timeout_ms_ == 0) return Status::kInvalidArgument;
  const Result<CanFrame> req =
      upload ? sdo_upload_request(node_, address) : sdo_download_request(node_, address, value, size_bytes);
  if (!req.ok()) return req.status();
  state_ = SdoClientState::kBusy;
  upload_ = upload;
  address_ = address;
  request_ = req.value();
  pending_ = request_;
  has_pending_ = true;
  sent_ = false;
  waiting_ = false;
  waited_ms_ = 0;
  attempts_left_ = retries_;
  value_ = upload ? 0 : value;
  size_bytes_ = upload ? 0 : size_bytes;
  abort_code_ = 0;
  return Status::kOk;
}

void SdoClient::cancel() {
  state_ = SdoClientState::kIdle;
  has_pending_ = false;
  waiting_ = false;
}

bool SdoClient::take_frame(CanFrame& out) {
  if (!has_pending_) return false;
  out = pending_;
  has_pending_ = false;
  if (state_ == SdoClientState::kBusy) {
    ++counters_.requests_sent;
    sent_ = true;
    waiting_ = true;
    waited_ms_ = 0;
  }
  return true;
}

void SdoClient::finish(SdoClientState state) {
  state_ = state;
  waiting_ = false;
  if (state != SdoClientState::kTimedOut) has_pending_ = false;
}

void SdoClient::on_frame(const CanFrame& frame) {
  if (frame.extended || frame.remote || frame.error || !valid_node_id(node_) ||
      frame.id != sdo_tx_cob_id(node_)) {
    return;  // not from our server
  }
  if (state_ != SdoClientState::kBusy || !sent_) {
    ++counters_.unexpected_frames;
    return;
  }
  const Result<SdoResponse> r = decode_sdo_response(frame, node_);
  if (!r.ok()) {
    ++counters_.protocol_errors;
    finish(SdoClientState::kFailed);
    return;
  }
  if (!sdo_matches(r.value(), address_)) {
    ++counters_.address_mismatches;
    return;
  }
  switch (r->kind) {
    case SdoResponseKind::kAbort:
      abort_code_ = r->abort_code;
      ++counters_.aborts;
      finish(SdoClientState::kAborted);
      return;
    case SdoResponseKind::kDownloadAck:
      if (upload_) break;
      finish(SdoClientState::kDone);
      return;
    case SdoResponseKind::kUploadData:
      if (!upload_) break;
      value_ = r->value;
      size_bytes_ = r->size_bytes;
      finish(SdoClientState::kDone);
      return;
  }
  ++counters_.protocol_errors;
  finish(SdoClientState::kFailed);
}

void SdoClient::on_time_passed(std::uint32_t elapsed_ms) {
  if (state_ != SdoClientState::kBusy || !waiting_) return;
  waited_ms_ = elapsed_ms >= timeout_ms_ - waited_ms_ ? timeout_ms_ : waited_ms_ + elapsed_ms;
  if (waited_ms_ < timeout_ms_) return;
  waiting_ = false;
  if (attempts_left_ > 0) {
    --attempts_left_;
    ++counters_.retries;
    pending_ = request_;
    has_pending_ = true;
    return;
  }
  ++counters_.timeouts;
  const Result<CanFrame> abort =
      sdo_abort_frame(node_, address_, kSdoAbortTimeout, SdoDirection::kClientToServer);
  if (abort.ok()) {
    pending_ = abort.value();
    has_pending_ = true;
  }
  finish(SdoClientState::kTimedOut);
}

Status SdoClient::status() const {
  switch (state_) {
    case SdoClientState::kDone:
      return Status::kOk;
    case SdoClientState::kTimedOut:
      return Status::kTimeout;
    case SdoClientState::kAborted:
      return Status::kDeviceFault;
    case SdoClientState::kFailed:
      return Status::kProtocolError;
    case SdoClientState::kIdle:
    case SdoClientState::kBusy:
      break;
  }
  return Status::kInvalidArgument;
}

}  // namespace hybridloc::hal::canopen
