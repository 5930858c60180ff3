#include "hybridloc/hal/canopen.h"

#include <cstring>

#include "hybridloc/hal/candump.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

namespace {

using test::notation;

using test::frame;

}  // namespace

TEST_GROUP(Canopen){};

TEST(Canopen, NmtVectorsForNode5) {
  STRCMP_EQUAL("000#0105", notation(nmt_frame(NmtCommand::kStart, 5)));
  STRCMP_EQUAL("000#0205", notation(nmt_frame(NmtCommand::kStop, 5)));
  STRCMP_EQUAL("000#8005", notation(nmt_frame(NmtCommand::kEnterPreOperational, 5)));
  STRCMP_EQUAL("000#8105", notation(nmt_frame(NmtCommand::kResetNode, 5)));
  STRCMP_EQUAL("000#8205", notation(nmt_frame(NmtCommand::kResetCommunication, 5)));
  STRCMP_EQUAL("000#0100", notation(nmt_frame(NmtCommand::kStart, 0)));  // all nodes
}

TEST(Canopen, NmtDecodeAndRejects) {
  const Result<NmtRequest> r = decode_nmt(frame("000#8205"));
  CHECK(r.ok());
  CHECK(r->command == NmtCommand::kResetCommunication);
  LONGS_EQUAL(5, r->node);
  CHECK(decode_nmt(frame("000#0305")).status() == Status::kProtocolError);  // unknown command
  CHECK(decode_nmt(frame("000#0180")).status() == Status::kProtocolError);  // node 128
  CHECK(decode_nmt(frame("000#01")).status() == Status::kProtocolError);
  CHECK(decode_nmt(frame("001#0105")).status() == Status::kProtocolError);
  CHECK(nmt_frame(NmtCommand::kStart, 128).status() == Status::kInvalidArgument);
  CHECK(nmt_frame(static_cast<NmtCommand>(0x03), 5).status() == Status::kInvalidArgument);
}

TEST(Canopen, HeartbeatVectorsForNode5) {
  const Result<Heartbeat> boot = decode_heartbeat(frame("705#00"));
  CHECK(boot.ok());
  LONGS_EQUAL(5, boot->node);
  CHECK(boot->state == NmtState::kBootUp);
  CHECK(decode_heartbeat(frame("705#7F"))->state == NmtState::kPreOperational);
  CHECK(decode_heartbeat(frame("705#05"))->state == NmtState::kOperational);
  CHECK(decode_heartbeat(frame("705#04"))->state == NmtState::kStopped);
  STRCMP_EQUAL("pre-operational", nmt_state_name(NmtState::kPreOperational));
}

TEST(Canopen, HeartbeatToggleBitIsMasked) {
  const Result<Heartbeat> h = decode_heartbeat(frame("705#85"));
  CHECK(h.ok());
  CHECK(h->state == NmtState::kOperational);
  CHECK(h->toggle);
  CHECK(decode_heartbeat(frame("705#FF"))->state == NmtState::kPreOperational);
  CHECK_FALSE(decode_heartbeat(frame("705#05"))->toggle);
}

TEST(Canopen, HeartbeatRejects) {
  CHECK(decode_heartbeat(frame("705#03")).status() == Status::kProtocolError);    // unknown state
  CHECK(decode_heartbeat(frame("705#0500")).status() == Status::kProtocolError);  // two bytes
  CHECK(decode_heartbeat(frame("705#")).status() == Status::kProtocolError);
  CHECK(decode_heartbeat(frame("185#05")).status() == Status::kProtocolError);  // a TPDO
  CHECK(decode_heartbeat(frame("700#05")).status() == Status::kProtocolError);  // node 0
  CHECK(decode_heartbeat(frame("705#R1")).status() == Status::kProtocolError);  // remote
}

TEST(Canopen, HeartbeatEncode) {
  STRCMP_EQUAL("705#7F", notation(heartbeat_frame(5, NmtState::kPreOperational)));
  STRCMP_EQUAL("705#00", notation(heartbeat_frame(5, NmtState::kBootUp)));
  STRCMP_EQUAL("77F#85", notation(heartbeat_frame(127, NmtState::kOperational, true)));
  CHECK(heartbeat_frame(0, NmtState::kBootUp).status() == Status::kInvalidArgument);
}

TEST(Canopen, CobIdsOfNode5) {
  LONGS_EQUAL(0x085, emcy_cob_id(5));
  LONGS_EQUAL(0x585, sdo_tx_cob_id(5));
  LONGS_EQUAL(0x605, sdo_rx_cob_id(5));
  LONGS_EQUAL(0x705, heartbeat_cob_id(5));
  LONGS_EQUAL(0x185, tpdo_cob_id(1, 5));
  LONGS_EQUAL(0x485, tpdo_cob_id(4, 5));
  LONGS_EQUAL(0x205, rpdo_cob_id(1, 5));
  LONGS_EQUAL(0x505, rpdo_cob_id(4, 5));
  CHECK(valid_node_id(1) && valid_node_id(127));
  CHECK_FALSE(valid_node_id(0) || valid_node_id(128));
}

TEST(Canopen, ClassifyCobIds) {
  CHECK(classify_cob_id(0x000).kind == CobKind::kNmt);
  CHECK(classify_cob_id(0x080).kind == CobKind::kSync);
  CHECK(classify_cob_id(0x085).kind == CobKind::kEmcy);
  const CobIdInfo t3 = classify_cob_id(0x385);
  CHECK(t3.kind == CobKind::kTpdo);
  LONGS_EQUAL(3, t3.pdo_number);
  LONGS_EQUAL(5, t3.node);
  const CobIdInfo r2 = classify_cob_id(0x30A);
  CHECK(r2.kind == CobKind::kRpdo);
  LONGS_EQUAL(2, r2.pdo_number);
  LONGS_EQUAL(10, r2.node);
  CHECK(classify_cob_id(0x585).kind == CobKind::kSdoTx);
  CHECK(classify_cob_id(0x605).kind == CobKind::kSdoRx);
  CHECK(classify_cob_id(0x77F).kind == CobKind::kHeartbeat);
  CHECK(classify_cob_id(0x105).kind == CobKind::kOther);
  CHECK(classify_cob_id(0x700).kind == CobKind::kOther);
  CHECK(classify_cob_id(0x800).kind == CobKind::kOther);
  LONGS_EQUAL(0, classify_cob_id(0x105).node);
}

TEST(Canopen, EmcyDecode) {
  const Result<Emcy> e = decode_emcy(frame("085#1081110102030405"));
  CHECK(e.ok());
  LONGS_EQUAL(5, e->node);
  LONGS_EQUAL(0x8110, e->code);
  LONGS_EQUAL(0x11, e->error_register);
  LONGS_EQUAL(5, e->vendor_len);
  LONGS_EQUAL(0x05, e->vendor[4]);
  STRCMP_EQUAL("CAN overrun (objects lost)", emcy_code_name(e->code));
}

TEST(Canopen, EmcyShortFramesWithCodeAndRegisterAreAccepted) {
  const Result<Emcy> e = decode_emcy(frame("081#308101"));
  CHECK(e.ok());
  LONGS_EQUAL(0x8130, e->code);
  LONGS_EQUAL(0, e->vendor_len);
  CHECK(decode_emcy(frame("081#3081")).status() == Status::kProtocolError);
  CHECK(decode_emcy(frame("080#0000000000000000")).status() == Status::kProtocolError);  // SYNC
  CHECK(decode_emcy(frame("185#0000000000000000")).status() == Status::kProtocolError);
}

TEST(Canopen, EmcyCodeNames) {
  STRCMP_EQUAL("error reset or no error", emcy_code_name(0x0000));
  STRCMP_EQUAL("CAN in error passive mode", emcy_code_name(0x8120));
  STRCMP_EQUAL("life guard or heartbeat error", emcy_code_name(0x8130));
  STRCMP_EQUAL("recovered from bus-off", emcy_code_name(0x8140));
  STRCMP_EQUAL("voltage", emcy_code_name(0x3210));
  STRCMP_EQUAL("temperature", emcy_code_name(0x4310));
  STRCMP_EQUAL("monitoring", emcy_code_name(0x8611));
  STRCMP_EQUAL("device specific", emcy_code_name(0xFF01));
  STRCMP_EQUAL("unknown error code", emcy_code_name(0x0123));
}

TEST(Canopen, EmcyEncode) {
  const std::uint8_t vendor[2] = {0xAA, 0xBB};
  STRCMP_EQUAL("085#408101AABB000000", notation(emcy_frame(5, 0x8140, 0x01, vendor)));
  const Result<Emcy> back = decode_emcy(emcy_frame(5, 0x8140, 0x01, vendor).value());
  CHECK(back.ok());
  LONGS_EQUAL(0x8140, back->code);
  LONGS_EQUAL(0xBB, back->vendor[1]);
  const std::uint8_t six[6] = {};
  CHECK(emcy_frame(5, 0, 0, six).status() == Status::kInvalidArgument);
  CHECK(emcy_frame(0, 0, 0).status() == Status::kInvalidArgument);
}
