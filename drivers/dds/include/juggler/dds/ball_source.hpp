#pragma once
// The ball tracker over Cyclone DDS: the HAL ball source of the `hil` and `lab` deployments.
#include <array>
#include <cstddef>
#include <cstdint>

#include "juggler/dds/domain.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/dds/sample_check.hpp"
#include "juggler/hal/interfaces.hpp"

namespace juggler::dds {

/// Reads `BallObservation` samples (idl/ball.idl) from a topic, checks them (sample_check.hpp)
/// and hands the accepted ones to the loop with their capture stamps on the HAL clock.
///
/// QoS: best effort, keep last `reader_depth` per tracker, volatile. A tracker stream is worth
/// only its newest samples: reliability would hold newer samples back while an old one is
/// repaired, which costs the estimator more than a lost sample does.
class DdsBallSource final : public hal::BallSource {
 public:
  /// Max samples taken from DDS per poll (more stay queued in the reader for the next poll).
  static constexpr std::size_t kTakeBatch = 32;

  /// `clock` stamps the receive times; it must outlive this object. No DDS entity yet.
  DdsBallSource(const DdsParams& params, const hal::Clock& clock);
  ~DdsBallSource() override;
  DdsBallSource(const DdsBallSource&) = delete;
  DdsBallSource& operator=(const DdsBallSource&) = delete;

  /// Creates the domain (from the XML config), participant, topic and reader. Main thread only;
  /// blocks briefly, allocates; throws std::runtime_error naming the DDS call that failed.
  void configure() override;
  /// Deletes the reader, topic and participant. Main thread only.
  void deactivate() override;

  /// Takes what arrived since the last call without blocking (one dds_take into preallocated
  /// buffers), checks each sample and writes the accepted ones, oldest first, into `out`.
  /// Returns how many were written, or -1 if the take failed or configure() was not called.
  /// Loop thread only; never blocks, never allocates.
  [[nodiscard]] int poll(std::span<hal::BallObservation> out) noexcept override;

  /// Blocks until a sample is waiting in the reader or `timeout_ns` passes; true if one is.
  /// NOT for the control loop (it blocks): for tools, benchmarks and non-real-time consumers.
  [[nodiscard]] bool wait(Nanos timeout_ns) noexcept;

  /// Counters by verdict and diagnostics. Read from the loop thread (or after it stopped).
  [[nodiscard]] const SampleCounters& counters() const noexcept { return filter_.counters(); }
  [[nodiscard]] const SampleFilter& filter() const noexcept { return filter_; }
  /// Writers matched so far (publication matched status). Main thread; after configure().
  [[nodiscard]] std::uint32_t matched_writers() const noexcept;

 private:
  void teardown() noexcept;

  DdsParams params_;
  const hal::Clock& clock_;
  SampleFilter filter_;
  TopicEndpoint endpoint_;
  std::int32_t reader_ = 0;  // dds_entity_t
  std::int32_t waitset_ = 0;
  // Preallocated take buffers; their types are opaque here (see ball_source.cpp).
  struct Buffers;
  Buffers* buffers_ = nullptr;
};

}  // namespace juggler::dds
