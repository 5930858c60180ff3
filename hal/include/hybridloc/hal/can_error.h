// SocketCAN error frames (delivered when CAN_RAW_ERR_FILTER asks for them): the class bits in the
// identifier and the controller status in data[1], decoded into named flags.
#pragma once

#include <cstdint>

#include "hybridloc/base/result.h"
#include "hybridloc/hal/can_frame.h"

namespace hybridloc::hal {

// Class bits (identifier of an error frame).
inline constexpr std::uint32_t kCanErrClassController = 0x004u;  // details in data[1]
inline constexpr std::uint32_t kCanErrClassBusOff = 0x040u;
inline constexpr std::uint32_t kCanErrClassRestarted = 0x100u;
// Controller status bits (data[1], meaningful with kCanErrClassController).
inline constexpr std::uint8_t kCanErrCtrlRxOverflow = 0x01;
inline constexpr std::uint8_t kCanErrCtrlTxOverflow = 0x02;
inline constexpr std::uint8_t kCanErrCtrlRxWarning = 0x04;
inline constexpr std::uint8_t kCanErrCtrlTxWarning = 0x08;
inline constexpr std::uint8_t kCanErrCtrlRxPassive = 0x10;
inline constexpr std::uint8_t kCanErrCtrlTxPassive = 0x20;

struct CanErrorInfo {
  std::uint32_t class_bits = 0;  // the raw class bits, including the ones not decoded below
  std::uint8_t controller = 0;   // raw data[1] when the controller class is set, else 0
  bool bus_off = false;          // the controller left the bus: the driver must recover it
  bool restarted = false;        // the controller came back after a bus-off
  bool rx_overflow = false;
  bool tx_overflow = false;
  bool warning = false;  // rx or tx error counter reached the warning level
  bool passive = false;  // rx or tx error counter reached the error-passive level
};

// kInvalidArgument when `frame` is not an error frame. A controller-class frame with fewer than two
// data bytes is decoded with its controller status as 0.
Result<CanErrorInfo> decode_can_error(const CanFrame& frame);

}  // namespace hybridloc::hal
