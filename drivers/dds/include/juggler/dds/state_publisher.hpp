#pragma once
// The juggler's state on a DDS topic (idl/juggler_state.idl), for operators and recorders.
#include <cstdint>

#include "juggler/dds/domain.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/dds/state_decimator.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::dds {

/// Publishes `JugglerState` samples on `params.state_topic`: reliable, keep last 64 (a monitor
/// wants every sample it can get; a write never waits for a slow reader, it fails and is
/// counted). As a telemetry consumer it publishes the cycles a StateDecimator picks at
/// `params.state_rate_hz`, and at the end of the run the last cycle if it was not picked, so a
/// monitor sees the final mode. Call `consume`, `finish` and `publish` from the telemetry drain
/// thread only, never from the control loop: a write may allocate and may block briefly.
class DdsStatePublisher final : public hal::TelemetryConsumer {
 public:
  explicit DdsStatePublisher(const DdsParams& params);
  ~DdsStatePublisher() override;
  DdsStatePublisher(const DdsStatePublisher&) = delete;
  DdsStatePublisher& operator=(const DdsStatePublisher&) = delete;

  /// Creates domain, participant, topic and writer. Main thread; throws std::runtime_error.
  void configure();
  void shutdown() noexcept;

  /// Publishes one cycle, whatever the rate. Telemetry drain thread only; never throws.
  void publish(const hal::CycleRecord& cycle) noexcept;
  /// Publishes `row`'s cycle if the decimator picks it. Telemetry drain thread.
  void consume(const hal::TelemetryRow& row) override;
  /// Publishes the run's last cycle unless it was picked already. Telemetry drain thread.
  void finish() override;
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;
  [[nodiscard]] std::uint64_t published() const noexcept { return published_; }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_; }

 private:
  DdsParams params_;
  StateDecimator decimator_;
  hal::CycleRecord last_{};
  bool last_pending_ = false;  ///< `last_` was consumed and not published
  TopicEndpoint endpoint_;
  std::int32_t writer_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace juggler::dds
