// CANopen (CiA 301) basics over CanFrame: COB-IDs of the predefined connection set, NMT command
// frames, heartbeat / boot-up and EMCY frames. Encoders for both sides of the wire (the master
// and the simulated drive), decoders that check the COB-ID, the length and the values.
#pragma once

#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/base/span.h"
#include "hybridloc/hal/can_frame.h"

namespace hybridloc::hal::canopen {

// ---- COB-IDs (11-bit), predefined connection set. Node ids are 1..127.
inline constexpr std::uint16_t kCobNmt = 0x000;
inline constexpr std::uint16_t kCobSync = 0x080;
inline constexpr std::uint16_t kCobEmcyBase = 0x080;
inline constexpr std::uint16_t kCobTpdoBase[4] = {0x180, 0x280, 0x380, 0x480};  // drive -> master
inline constexpr std::uint16_t kCobRpdoBase[4] = {0x200, 0x300, 0x400, 0x500};  // master -> drive
inline constexpr std::uint16_t kCobSdoTxBase = 0x580;  // server (drive) -> client (master)
inline constexpr std::uint16_t kCobSdoRxBase = 0x600;  // client (master) -> server (drive)
inline constexpr std::uint16_t kCobHeartbeatBase = 0x700;

constexpr bool valid_node_id(std::uint8_t node) {
  return node >= 1 && node <= kCanopenMaxNodeId;
}
// The COB-IDs of one node (node must be valid; these do not check).
constexpr std::uint16_t emcy_cob_id(std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobEmcyBase + node);
}
constexpr std::uint16_t sdo_tx_cob_id(std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobSdoTxBase + node);
}
constexpr std::uint16_t sdo_rx_cob_id(std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobSdoRxBase + node);
}
constexpr std::uint16_t heartbeat_cob_id(std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobHeartbeatBase + node);
}
// pdo_number 1..4.
constexpr std::uint16_t tpdo_cob_id(std::uint8_t pdo_number, std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobTpdoBase[(pdo_number - 1) & 3] + node);
}
constexpr std::uint16_t rpdo_cob_id(std::uint8_t pdo_number, std::uint8_t node) {
  return static_cast<std::uint16_t>(kCobRpdoBase[(pdo_number - 1) & 3] + node);
}

enum class CobKind : std::uint8_t { kNmt, kSync, kEmcy, kTpdo, kRpdo, kSdoTx, kSdoRx, kHeartbeat, kOther };
struct CobIdInfo {
  CobKind kind = CobKind::kOther;
  std::uint8_t node = 0;        // 1..127, 0 for NMT, SYNC and kOther
  std::uint8_t pdo_number = 0;  // 1..4 for PDOs, else 0
};
// What a standard-frame identifier is in the predefined connection set (kOther for the rest and for
// identifiers above 0x7FF).
CobIdInfo classify_cob_id(std::uint32_t id);

// ---- NMT: [command, node], node 0 = all nodes, on COB-ID 0.
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
struct NmtRequest {
  NmtCommand command = NmtCommand::kStart;
  std::uint8_t node = 0;  // 0 = all
};
// kInvalidArgument for node > 127 or an unknown command.
Result<CanFrame> nmt_frame(NmtCommand command, std::uint8_t node);
// kProtocolError unless COB-ID 0, two bytes, a known command and node <= 127.
Result<NmtRequest> decode_nmt(const CanFrame& frame);

// ---- Heartbeat / boot-up: one state byte on 0x700 + node. Bit 7 is the node-guarding toggle.
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
const char* nmt_state_name(NmtState state);
struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::kBootUp;
  bool toggle = false;  // bit 7 of the state byte (node guarding); masked off `state`
};
// kProtocolError unless COB-ID 0x701..0x77F, a data frame of exactly one byte, a known state.
Result<Heartbeat> decode_heartbeat(const CanFrame& frame);
Result<CanFrame> heartbeat_frame(std::uint8_t node, NmtState state, bool toggle = false);

// ---- EMCY on 0x080 + node: error code (u16 LE), error register, 5 vendor bytes.
inline constexpr std::uint16_t kEmcyNoError = 0x0000;
inline constexpr std::uint16_t kEmcyCanOverrun = 0x8110;
inline constexpr std::uint16_t kEmcyCanErrorPassive = 0x8120;
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;  // heartbeat or life guard error
inline constexpr std::uint16_t kEmcyBusOffRecovered = 0x8140;
inline constexpr std::size_t kEmcyVendorBytes = 5;

struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;             // object 0x1001
  std::uint8_t vendor[kEmcyVendorBytes] = {};  // manufacturer-specific; missing bytes are zero
  std::uint8_t vendor_len = 0;                 // vendor bytes present in the frame (0..5)
};
// The name of a common code, else of its class by the high nibble/byte ("monitoring", "voltage",
// ...), else "unknown error code". Never null.
const char* emcy_code_name(std::uint16_t code);
// kProtocolError unless COB-ID 0x081..0x0FF and a data frame of 3..8 bytes. Drives send 8; shorter
// frames that still carry the code and the register are accepted (see docs/protocols.md).
Result<Emcy> decode_emcy(const CanFrame& frame);
// Always 8 bytes; vendor data past `vendor.size()` is zero; more than 5 vendor bytes: kInvalidArgument.
Result<CanFrame> emcy_frame(std::uint8_t node, std::uint16_t code, std::uint8_t error_register,
                            Span<const std::uint8_t> vendor = Span<const std::uint8_t>());

}  // namespace hybridloc::hal::canopen
