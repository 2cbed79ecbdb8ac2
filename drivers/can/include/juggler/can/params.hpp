#pragma once
// Settings of the CAN ball source (the `can:` section of hil/lab) and of the publisher (the
// emulator's `can:` section, the juggler-can-ball tool). docs/can.md lists the keys.
#include <cstdint>
#include <string>

#include "juggler/can/assembler.hpp"

namespace juggler::can {

struct CanParams {
  std::string interface = "vcan0";  ///< the SocketCAN interface (vcan0, can0, ...)
  AssemblerParams check;            ///< id base, tracker ids, the sample rules, silence timeout
  /// Kernel receive filters for exactly the configured trackers' ids (CAN_RAW_FILTER); false
  /// takes every frame on the bus (bring-up: unknown ids are then counted, not filtered).
  bool kernel_filter = true;
  /// Error frames from the controller (CAN_RAW_ERR_FILTER, every class), decoded into faults.
  bool error_frames = true;
};

struct CanPublisherParams {
  std::string interface = "vcan0";
  std::uint32_t id_base = kDefaultIdBase;
  std::uint32_t tracker_id = 1;  ///< 0..15: the ids it sends on
};

}  // namespace juggler::can
