#include "hybridloc/hal/canopen.h"

#include "hybridloc/hal/byte_order.h"

namespace hybridloc::hal::canopen {

namespace {

bool known_nmt_command(std::uint8_t c) {
  switch (static_cast<NmtCommand>(c)) {
    case NmtCommand::kStart:
    case NmtCommand::kStop:
    case NmtCommand::kEnterPreOperational:
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication:
      return true;
  }
  return false;
}

bool known_nmt_state(std::uint8_t s) {
  switch (static_cast<NmtState>(s)) {
    case NmtState::kBootUp:
    case NmtState::kStopped:
    case NmtState::kOperational:
    case NmtState::kPreOperational:
      return true;
  }
  return false;
}

bool is_data_frame(const CanFrame& f) {
  return !f.extended && !f.remote && !f.error;
}

}  // namespace

CobIdInfo classify_cob_id(std::uint32_t id) {
  CobIdInfo info;
  if (id > kCanSffMask) return info;
  if (id == kCobNmt) {
    info.kind = CobKind::kNmt;
    return info;
  }
  if (id == kCobSync) {
    info.kind = CobKind::kSync;
    return info;
  }
  const std::uint8_t node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return info;
  const std::uint16_t base = static_cast<std::uint16_t>(id & 0x780);
  info.node = node;
  if (base == kCobEmcyBase) {
    info.kind = CobKind::kEmcy;
  } else if (base == kCobSdoTxBase) {
    info.kind = CobKind::kSdoTx;
  } else if (base == kCobSdoRxBase) {
    info.kind = CobKind::kSdoRx;
  } else if (base == kCobHeartbeatBase) {
    info.kind = CobKind::kHeartbeat;
  } else {
    for (std::uint8_t n = 0; n < 4; ++n) {
      if (base == kCobTpdoBase[n]) {
        info.kind = CobKind::kTpdo;
        info.pdo_number = static_cast<std::uint8_t>(n + 1);
      } else if (base == kCobRpdoBase[n]) {
        info.kind = CobKind::kRpdo;
        info.pdo_number = static_cast<std::uint8_t>(n + 1);
      }
    }
    if (info.kind == CobKind::kOther) info.node = 0;
  }
  return info;
}

Result<CanFrame> nmt_frame(NmtCommand command, std::uint8_t node) {
  if (node > kCanopenMaxNodeId || !known_nmt_command(static_cast<std::uint8_t>(command))) {
    return Status::kInvalidArgument;
  }
  const std::uint8_t data[2] = {static_cast<std::uint8_t>(command), node};
  return make_can_frame(kCobNmt, data);
}

Result<NmtRequest> decode_nmt(const CanFrame& frame) {
  if (!is_data_frame(frame) || frame.id != kCobNmt || frame.dlc != 2) return Status::kProtocolError;
  if (!known_nmt_command(frame.data[0]) || frame.data[1] > kCanopenMaxNodeId) return Status::kProtocolError;
  NmtRequest r;
  r.command = static_cast<NmtCommand>(frame.data[0]);
  r.node = frame.data[1];
  return r;
}

const char* nmt_state_name(NmtState state) {
  switch (state) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "unknown";
}

Result<Heartbeat> decode_heartbeat(const CanFrame& frame) {
  if (!is_data_frame(frame) || frame.dlc != 1) return Status::kProtocolError;
  const CobIdInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kHeartbeat) return Status::kProtocolError;
  const std::uint8_t state = frame.data[0] & 0x7F;
  if (!known_nmt_state(state)) return Status::kProtocolError;
  Heartbeat h;
  h.node = info.node;
  h.state = static_cast<NmtState>(state);
  h.toggle = (frame.data[0] & 0x80) != 0;
  return h;
}

Result<CanFrame> heartbeat_frame(std::uint8_t node, NmtState state, bool toggle) {
  if (!valid_node_id(node) || !known_nmt_state(static_cast<std::uint8_t>(state)))
    return Status::kInvalidArgument;
  const std::uint8_t data[1] = {
      static_cast<std::uint8_t>(static_cast<std::uint8_t>(state) | (toggle ? 0x80 : 0))};
  return make_can_frame(heartbeat_cob_id(node), data);
}

const char* emcy_code_name(std::uint16_t code) {
  switch (code) {
    case kEmcyNoError:
      return "error reset or no error";
    case kEmcyCanOverrun:
      return "CAN overrun (objects lost)";
    case kEmcyCanErrorPassive:
      return "CAN in error passive mode";
    case kEmcyHeartbeat:
      return "life guard or heartbeat error";
    case kEmcyBusOffRecovered:
      return "recovered from bus-off";
    default:
      break;
  }
  // CiA 301 error code classes.
  if ((code & 0xFF00) == 0xFF00) return "device specific";
  switch (code & 0xF000) {
    case 0x1000:
      return "generic error";
    case 0x2000:
      return "current";
    case 0x3000:
      return "voltage";
    case 0x4000:
      return "temperature";
    case 0x5000:
      return "device hardware";
    case 0x6000:
      return "device software";
    case 0x7000:
      return "additional modules";
    case 0x8000:
      return "monitoring";
    case 0x9000:
      return "external error";
    case 0xF000:
      return "additional functions";
    default:
      break;
  }
  return "unknown error code";
}

Result<Emcy> decode_emcy(const CanFrame& frame) {
  if (!is_data_frame(frame) || frame.dlc < 3) return Status::kProtocolError;
  const CobIdInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kEmcy) return Status::kProtocolError;
  Emcy e;
  e.node = info.node;
  e.code = get_u16_le(&frame.data[0]);
  e.error_register = frame.data[2];
  e.vendor_len = static_cast<std::uint8_t>(frame.dlc - 3);
  for (std::uint8_t i = 0; i < e.vendor_len; ++i) e.vendor[i] = frame.data[3 + i];
  return e;
}

Result<CanFrame> emcy_frame(std::uint8_t node, std::uint16_t code, std::uint8_t error_register,
                            Span<const std::uint8_t> vendor) {
  if (!valid_node_id(node) || vendor.size() > kEmcyVendorBytes) return Status::kInvalidArgument;
  std::uint8_t data[8] = {};
  put_u16_le(&data[0], code);
  data[2] = error_register;
  for (std::size_t i = 0; i < vendor.size(); ++i) data[3 + i] = vendor[i];
  return make_can_frame(emcy_cob_id(node), data);
}

}  // namespace hybridloc::hal::canopen
