#pragma once
// SocketCAN error frames (linux/can/error.h: the class in the can_id, details in the payload)
// decoded into the CAN ball source's documented faults (docs/can.md, "Faults"). Pure; noexcept.
#include <array>
#include <cstddef>
#include <cstdint>

#include "juggler/can/codec.hpp"

namespace juggler::can {

/// Linux's error classes (can_id bits of an error frame) and controller status bits (data[1]).
namespace err {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
/// Every class: the mask CAN_RAW_ERR_FILTER is set to.
inline constexpr std::uint32_t kAllClasses = 0x1FF;
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01;
inline constexpr std::uint8_t kCtrlTxOverflow = 0x02;
inline constexpr std::uint8_t kCtrlRxWarning = 0x04;
inline constexpr std::uint8_t kCtrlTxWarning = 0x08;
inline constexpr std::uint8_t kCtrlRxPassive = 0x10;
inline constexpr std::uint8_t kCtrlTxPassive = 0x20;
inline constexpr std::uint8_t kCtrlActive = 0x40;
}  // namespace err

/// The faults an error frame can report. Only kBusOff stops the ball source (it latches and
/// `poll` fails from then on: the supervisor's ball_source_error, HOLD then STOP); the others are
/// counted and reported: frames still arrive and each is protected by its own CRC and counter.
enum class CanFault : std::uint8_t {
  kBusOff,              ///< the controller went bus-off: no frame reaches us any more
  kErrorPassive,        ///< rx or tx error counter above 127 (error-passive)
  kErrorWarning,        ///< rx or tx error counter above 96 (warning level)
  kControllerOverflow,  ///< the controller's rx or tx buffer overflowed: frames were lost
  kBusError,            ///< protocol violation, bus error, no ACK, transceiver or arbitration
                        ///< trouble, tx timeout
  kRestarted,           ///< the controller restarted after bus-off
  kErrorActive,         ///< back to error-active (the counters fell below 128)
  kCount,
};
inline constexpr std::size_t kCanFaultCount = static_cast<std::size_t>(CanFault::kCount);
[[nodiscard]] const char* to_string(CanFault f) noexcept;

/// Bit i set: CanFault i is reported by the frame.
using CanFaultBits = std::uint32_t;
[[nodiscard]] constexpr bool has(CanFaultBits bits, CanFault f) noexcept {
  return ((bits >> static_cast<unsigned>(f)) & 1u) != 0;
}

/// The faults one error frame reports (0 for a frame without kErrFlag). `frame.id` carries the
/// error classes, data[1] the controller status (read only when the class says so).
[[nodiscard]] CanFaultBits decode_error_frame(const Frame& frame) noexcept;

}  // namespace juggler::can
