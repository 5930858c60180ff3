#include "hybridloc/hal/canopen_sdo_client.h"

#include <cstring>

#include "hybridloc/hal/candump.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

namespace {

using test::frame;

// The frame the client wants to send, in candump notation, or "<none>".
const char* sent(SdoClient& c) {
  static char buf[kCandumpLineCapacity];
  CanFrame f;
  if (!c.take_frame(f)) return "<none>";
  if (!format_can_frame_text(f, buf).ok()) return "<invalid>";
  return buf;
}

constexpr SdoAddress kStatusword{0x6041, 0};
constexpr SdoAddress kPosition{0x6064, 0};

}  // namespace

TEST_GROUP(SdoClient){};

TEST(SdoClient, ReadCompletesWithTheValue) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  CHECK(c.busy());
  STRCMP_EQUAL("605#4041600000000000", sent(c));
  STRCMP_EQUAL("<none>", sent(c));
  c.on_frame(frame("585#4B41600037060000"));
  CHECK(c.state() == SdoClientState::kDone);
  CHECK(c.status() == Status::kOk);
  LONGS_EQUAL(0x0637, c.value());
  LONGS_EQUAL(2, c.size_bytes());
  LONGS_EQUAL(1, c.counters().requests_sent);
}

TEST(SdoClient, WriteCompletesOnTheAck) {
  SdoClient c(5);
  CHECK(c.start_download({0x6060, 0}, 1, 1) == Status::kOk);
  STRCMP_EQUAL("605#2F60600001000000", sent(c));
  c.on_frame(frame("585#6060600000000000"));
  CHECK(c.status() == Status::kOk);
}

TEST(SdoClient, ShortReplyIsAccepted) {
  SdoClient c(5);
  CHECK(c.start_upload({0x6061, 0}) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#4F61600001"));
  CHECK(c.status() == Status::kOk);
  LONGS_EQUAL(1, c.value());
}

TEST(SdoClient, TimeoutRetriesOnceThenAbortsTheTransfer) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  STRCMP_EQUAL("605#4041600000000000", sent(c));
  c.on_time_passed(299);
  CHECK(c.busy());
  STRCMP_EQUAL("<none>", sent(c));
  c.on_time_passed(1);
  CHECK(c.busy());
  STRCMP_EQUAL("605#4041600000000000", sent(c));  // the retry
  LONGS_EQUAL(1, c.counters().retries);
  c.on_time_passed(300);
  CHECK(c.state() == SdoClientState::kTimedOut);
  CHECK(c.status() == Status::kTimeout);
  STRCMP_EQUAL("605#8041600000000405", sent(c));  // abort 0x05040000 to the server
  STRCMP_EQUAL("<none>", sent(c));
  LONGS_EQUAL(2, c.counters().requests_sent);
  LONGS_EQUAL(1, c.counters().timeouts);
}

TEST(SdoClient, AnswerToTheRetryCompletes) {
  SdoClient c(5);
  CHECK(c.start_upload(kPosition) == Status::kOk);
  sent(c);
  c.on_time_passed(400);
  sent(c);
  c.on_frame(frame("585#4364600040E20100"));
  CHECK(c.status() == Status::kOk);
  LONGS_EQUAL(123456, c.value());
}

TEST(SdoClient, TimeOnlyCountsAfterTheRequestWasTaken) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  c.on_time_passed(10000);
  CHECK(c.busy());
  LONGS_EQUAL(0, c.counters().retries);
  STRCMP_EQUAL("605#4041600000000000", sent(c));
}

TEST(SdoClient, CustomTimeoutAndNoRetry) {
  SdoClient c(5, 50, 0);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  sent(c);
  c.on_time_passed(49);
  CHECK(c.busy());
  c.on_time_passed(1);
  CHECK(c.state() == SdoClientState::kTimedOut);
}

TEST(SdoClient, AbortEndsWithTheCode) {
  SdoClient c(5);
  CHECK(c.start_download({0x6099, 0}, 7, 4) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#8099600000000206"));
  CHECK(c.state() == SdoClientState::kAborted);
  CHECK(c.status() == Status::kDeviceFault);
  LONGS_EQUAL(0x06020000, c.abort_code());
  LONGS_EQUAL(1, c.counters().aborts);
}

TEST(SdoClient, AnswerForAnotherIndexIsIgnoredAndCounted) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#4364600040E20100"));  // about 0x6064
  CHECK(c.busy());
  LONGS_EQUAL(1, c.counters().address_mismatches);
  c.on_frame(frame("585#4B41600037060000"));
  CHECK(c.status() == Status::kOk);
}

TEST(SdoClient, WrongKindOfAnswerFails) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#6041600000000000"));  // a write ack to a read
  CHECK(c.state() == SdoClientState::kFailed);
  CHECK(c.status() == Status::kProtocolError);
  LONGS_EQUAL(1, c.counters().protocol_errors);
}

TEST(SdoClient, UndecodableAnswerFails) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#4B41600037"));  // says 2 bytes, carries 1
  CHECK(c.status() == Status::kProtocolError);
}

TEST(SdoClient, OtherNodesAndStaleAnswersAreIgnored) {
  SdoClient c(5);
  c.on_frame(frame("585#4B41600037060000"));  // idle
  LONGS_EQUAL(1, c.counters().unexpected_frames);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  c.on_frame(frame("585#4B41600037060000"));  // before our request went out
  CHECK(c.busy());
  LONGS_EQUAL(2, c.counters().unexpected_frames);
  sent(c);
  c.on_frame(frame("586#4B41600037060000"));
  c.on_frame(frame("705#05"));
  CHECK(c.busy());
  c.on_frame(frame("585#4B41600038060000"));
  LONGS_EQUAL(0x0638, c.value());
}

TEST(SdoClient, StartWhileBusyOrWithBadArgumentsIsRefused) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  CHECK(c.start_upload(kPosition) == Status::kInvalidArgument);
  CHECK(c.status() == Status::kInvalidArgument);  // no result yet
  c.cancel();
  CHECK(c.state() == SdoClientState::kIdle);
  STRCMP_EQUAL("<none>", sent(c));
  CHECK(c.start_download(kPosition, 0, 5) == Status::kInvalidArgument);
  SdoClient bad(0);
  CHECK(bad.start_upload(kStatusword) == Status::kInvalidArgument);
}

TEST(SdoClient, NextTransferAfterDone) {
  SdoClient c(5);
  CHECK(c.start_upload(kStatusword) == Status::kOk);
  sent(c);
  c.on_frame(frame("585#4B41600037060000"));
  CHECK(c.start_upload(kPosition) == Status::kOk);
  STRCMP_EQUAL("605#4064600000000000", sent(c));
  c.on_frame(frame("585#4B41600037060000"));  // late duplicate of the first answer
  CHECK(c.busy());
  c.on_frame(frame("585#4364600040E20100"));
  LONGS_EQUAL(123456, c.value());
}
