// SdoClient: one expedited SDO transfer at a time to one node, as a pure state machine. It makes
// the request frame, takes every received frame and the time that passed (no clock inside), and
// ends done (with the value read), aborted (with the abort code), timed out, or failed.
//
//   start_upload / start_download -> take_frame (send it) -> on_frame / on_time_passed ... -> state()
//
// Retry policy: an attempt times out `timeout_ms` after its request was taken; the same request is
// then queued again, up to `retries` times; after the last attempt the client queues an abort frame
// (code 0x05040000, SDO protocol timed out) for the server and ends kTimedOut. Time only counts
// while a taken request waits for its answer.
// Frames on other COB-IDs, and answers whose index/subindex differ from the request's (a late answer
// to an earlier transfer), are ignored and counted; an answer of the wrong kind for our address, or
// an undecodable one, ends the transfer kFailed (kProtocolError). Answers before the first request was
// taken are stale and ignored. Take the final abort frame before starting the next transfer: a start
// drops a frame still pending.
#pragma once

#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/can_frame.h"
#include "hybridloc/hal/canopen_sdo.h"
#include "hybridloc/hal/config.h"

namespace hybridloc::hal::canopen {

enum class SdoClientState : std::uint8_t {
  kIdle,      // nothing started (or cancelled)
  kBusy,      // a transfer is running
  kDone,      // the server confirmed; value() holds the value read by an upload
  kAborted,   // the server aborted; abort_code() says why
  kTimedOut,  // no answer after all attempts
  kFailed,    // the server answered something that is not a valid answer to our request
};

struct SdoClientCounters {
  std::uint32_t requests_sent = 0;  // request frames taken, retries included
  std::uint32_t retries = 0;
  std::uint32_t timeouts = 0;            // transfers ended kTimedOut
  std::uint32_t aborts = 0;              // transfers ended kAborted
  std::uint32_t protocol_errors = 0;     // transfers ended kFailed
  std::uint32_t address_mismatches = 0;  // answers about another index/subindex, ignored
  std::uint32_t unexpected_frames = 0;   // answers from our server while none is awaited, ignored
};

class SdoClient {
 public:
  // `node` 1..127 (else every start_* returns kInvalidArgument); timeout_ms > 0 per attempt.
  explicit SdoClient(std::uint8_t node, std::uint32_t timeout_ms = kSdoDefaultTimeoutMs,
                     std::uint8_t retries = kSdoDefaultRetries);

  // Start a read / a write of the low `size_bytes` (1..4) bytes of `value`. kInvalidArgument when a
  // transfer is running, or for a bad node or size.
  Status start_upload(SdoAddress address);
  Status start_download(SdoAddress address, std::uint32_t value, std::uint8_t size_bytes);
  // Back to kIdle; a running transfer is dropped without an abort frame.
  void cancel();

  // The frame to transmit now (a request, a retry, or the final abort), at most one at a time.
  // Returns false when there is nothing to send.
  bool take_frame(CanFrame& out);
  // Every received frame may be passed; frames not from our server are ignored.
  void on_frame(const CanFrame& frame);
  void on_time_passed(std::uint32_t elapsed_ms);

  SdoClientState state() const { return state_; }
  bool busy() const { return state_ == SdoClientState::kBusy; }
  // kOk (done), kTimeout, kDeviceFault (aborted by the server), kProtocolError (failed), and
  // kInvalidArgument while idle or busy (no result yet).
  Status status() const;
  std::uint32_t value() const { return value_; }            // kDone after an upload
  std::uint8_t size_bytes() const { return size_bytes_; }   // of the value read or written
  std::uint32_t abort_code() const { return abort_code_; }  // kAborted
  SdoAddress address() const { return address_; }
  const SdoClientCounters& counters() const { return counters_; }

 private:
  Status start(SdoAddress address, bool upload, std::uint32_t value, std::uint8_t size_bytes);
  void finish(SdoClientState state);

  std::uint8_t node_;
  std::uint32_t timeout_ms_;
  std::uint8_t retries_;
  SdoClientState state_ = SdoClientState::kIdle;
  bool upload_ = false;
  SdoAddress address_;
  CanFrame request_;
  CanFrame pending_;
  bool has_pending_ = false;
  bool sent_ = false;     // this transfer's request was taken at least once
  bool waiting_ = false;  // the request was taken and its answer is awaited
  std::uint32_t waited_ms_ = 0;
  std::uint8_t attempts_left_ = 0;
  std::uint32_t value_ = 0;
  std::uint8_t size_bytes_ = 0;
  std::uint32_t abort_code_ = 0;
  SdoClientCounters counters_;
};

}  // namespace hybridloc::hal::canopen
