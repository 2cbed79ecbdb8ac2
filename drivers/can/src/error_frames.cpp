#include "juggler/can/error_frames.hpp"

namespace juggler::can {

const char* to_string(CanFault f) noexcept {
  switch (f) {
    case CanFault::kBusOff: return "bus_off";
    case CanFault::kErrorPassive: return "error_passive";
    case CanFault::kErrorWarning: return "error_warning";
    case CanFault::kControllerOverflow: return "controller_overflow";
    case CanFault::kBusError: return "bus_error";
    case CanFault::kRestarted: return "restarted";
    case CanFault::kErrorActive: return "error_active";
    case CanFault::kCount: break;
  }
  return "?";
}

CanFaultBits decode_error_frame(const Frame& f) noexcept {
  if ((f.id & kErrFlag) == 0) return 0;
  const std::uint32_t cls = f.id & err::kAllClasses;
  CanFaultBits bits = 0;
  auto set = [&bits](CanFault x) { bits |= 1u << static_cast<unsigned>(x); };
  if ((cls & err::kBusOff) != 0) set(CanFault::kBusOff);
  if ((cls & err::kRestarted) != 0) set(CanFault::kRestarted);
  if ((cls & (err::kProtocol | err::kBusError | err::kNoAck | err::kTransceiver |
              err::kLostArbitration | err::kTxTimeout)) != 0) {
    set(CanFault::kBusError);
  }
  if ((cls & err::kController) != 0) {
    const std::uint8_t ctrl = f.dlc >= 2 ? f.data[1] : 0;
    if ((ctrl & (err::kCtrlRxPassive | err::kCtrlTxPassive)) != 0) set(CanFault::kErrorPassive);
    if ((ctrl & (err::kCtrlRxWarning | err::kCtrlTxWarning)) != 0) set(CanFault::kErrorWarning);
    if ((ctrl & (err::kCtrlRxOverflow | err::kCtrlTxOverflow)) != 0)
      set(CanFault::kControllerOverflow);
    if ((ctrl & err::kCtrlActive) != 0) set(CanFault::kErrorActive);
  }
  return bits;
}

}  // namespace juggler::can
