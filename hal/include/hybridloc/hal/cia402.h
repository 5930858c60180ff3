// CiA 402 (drives and motion control): statusword decoding into the device-control states, the
// controlword commands and bits, and the object indices the pan/tilt axes use.
#pragma once

#include <cstdint>

namespace hybridloc::hal::cia402 {

// Objects (index; subindex 0).
inline constexpr std::uint16_t kObjControlword = 0x6040;          // U16
inline constexpr std::uint16_t kObjStatusword = 0x6041;           // U16
inline constexpr std::uint16_t kObjModesOfOperation = 0x6060;     // I8
inline constexpr std::uint16_t kObjModesDisplay = 0x6061;         // I8
inline constexpr std::uint16_t kObjPositionActual = 0x6064;       // I32
inline constexpr std::uint16_t kObjTargetPosition = 0x607A;       // I32
inline constexpr std::uint16_t kObjProfileVelocity = 0x6081;      // U32
inline constexpr std::uint16_t kObjProfileAcceleration = 0x6083;  // U32
inline constexpr std::uint16_t kObjProfileDeceleration = 0x6084;  // U32
inline constexpr std::uint16_t kObjProducerHeartbeatMs = 0x1017;  // U16, ms
inline constexpr std::int8_t kModeProfilePosition = 1;

// Controlword commands (bits 0-3, 7) and bits.
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;  // acts on the rising edge of bit 7
inline constexpr std::uint16_t kCwNewSetPoint = 1u << 4;
inline constexpr std::uint16_t kCwChangeImmediately = 1u << 5;
inline constexpr std::uint16_t kCwRelative = 1u << 6;
inline constexpr std::uint16_t kCwHalt = 1u << 8;

// Statusword bits.
inline constexpr std::uint16_t kSwWarning = 1u << 7;
inline constexpr std::uint16_t kSwTargetReached = 1u << 10;
inline constexpr std::uint16_t kSwSetPointAck = 1u << 12;     // profile position
inline constexpr std::uint16_t kSwFollowingError = 1u << 13;  // profile position

enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,   // (0x4F, 0x00)
  kSwitchOnDisabled,     // (0x4F, 0x40)
  kReadyToSwitchOn,      // (0x6F, 0x21)
  kSwitchedOn,           // (0x6F, 0x23)
  kOperationEnabled,     // (0x6F, 0x27)
  kQuickStopActive,      // (0x6F, 0x07)
  kFaultReactionActive,  // (0x4F, 0x0F)
  kFault,                // (0x4F, 0x08)
  kUnknown,              // no pattern matches
};

// The state by the (mask, value) pairs of CiA 402.
DriveState decode_statusword(std::uint16_t statusword);
const char* drive_state_name(DriveState state);

// The statusword a drive in `state` reports: the state's pattern (with bit 4 "voltage enabled" set
// where the power stage is on) ORed with `flags` (e.g. remote 0x0200, kSwTargetReached); bits 0-6
// (the state and "voltage enabled") are taken from the pattern, not from `flags`. kUnknown -> flags
// with bits 0-3, 5 and 6 clear. decode_statusword(encode_statusword(s, f)) == s for every known state.
std::uint16_t encode_statusword(DriveState state, std::uint16_t flags);

// The device-control command a controlword carries (bits 0-3 and 7, as the CiA 402 table reads it).
enum class ControlwordCommand : std::uint8_t {
  kDisableVoltage,   // xxxx xx0x
  kQuickStop,        // xxxx x01x
  kShutdown,         // xxxx x110
  kSwitchOn,         // xxxx 0111
  kEnableOperation,  // xxxx 1111
  kFaultReset,       // bit 7 set (acts on its rising edge)
};
ControlwordCommand decode_controlword_command(std::uint16_t controlword);
const char* controlword_command_name(ControlwordCommand command);
constexpr bool is_fault(DriveState s) {
  return s == DriveState::kFault || s == DriveState::kFaultReactionActive;
}

}  // namespace hybridloc::hal::cia402
