#pragma once
// The juggler's state read from its DDS topic (idl/juggler_state.idl): the monitor's end, for
// tools and tests (`juggler-dds-state watch`). Not for the control loop.
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/dds/domain.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/dds/wire/juggler_state.h"

namespace juggler::dds {

using StateSample = juggler_dds_wire_JugglerState;

/// Reads `JugglerState` samples on `params.state_topic`: reliable (matching the publisher),
/// keep last 256, volatile (a sample published before the reader matched is not seen).
class DdsStateReader {
 public:
  explicit DdsStateReader(const DdsParams& params);
  ~DdsStateReader();
  DdsStateReader(const DdsStateReader&) = delete;
  DdsStateReader& operator=(const DdsStateReader&) = delete;

  /// Creates domain, participant, topic, reader and a waitset. Main thread; throws
  /// std::runtime_error naming the DDS call or the interface.
  void configure();
  void shutdown() noexcept;

  /// Blocks until a sample waits or `timeout_ns` passes; true if one waits.
  [[nodiscard]] bool wait(std::int64_t timeout_ns) noexcept;
  /// Takes what arrived, oldest first, into `out`; returns how many, or -1 on a DDS error.
  [[nodiscard]] int take(std::span<StateSample> out) noexcept;
  /// Writers matched now.
  [[nodiscard]] std::uint32_t matched_writers() const noexcept;

 private:
  DdsParams params_;
  TopicEndpoint endpoint_;
  std::int32_t reader_ = 0;
  std::int32_t waitset_ = 0;
};

}  // namespace juggler::dds
