#pragma once
// The juggler's state on a DDS topic (idl/juggler_state.idl), for operators and recorders.
#include <cstdint>

#include "juggler/dds/params.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::dds {

/// Publishes one `JugglerState` per hal::CycleRecord on `params.state_topic`: reliable, keep last
/// 64 (a monitor wants every cycle it can get; the writer never blocks the drain thread for long
/// because the history bounds what is kept). Call from the telemetry drain thread only, never
/// from the control loop: a write may allocate and may block briefly.
class DdsStatePublisher {
 public:
  explicit DdsStatePublisher(const DdsParams& params);
  ~DdsStatePublisher();
  DdsStatePublisher(const DdsStatePublisher&) = delete;
  DdsStatePublisher& operator=(const DdsStatePublisher&) = delete;

  /// Creates domain, participant, topic and writer. Main thread; throws std::runtime_error.
  void configure();
  void shutdown() noexcept;

  /// Publishes one cycle. Telemetry drain thread only; never throws.
  void publish(const hal::CycleRecord& cycle) noexcept;
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;
  [[nodiscard]] std::uint64_t published() const noexcept { return published_; }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_; }

 private:
  DdsParams params_;
  std::int32_t participant_ = 0;
  std::int32_t topic_ = 0;
  std::int32_t writer_ = 0;
  bool domain_held_ = false;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace juggler::dds
