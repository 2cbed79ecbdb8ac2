#pragma once
// The tracker side of the ball topic: what the emulator (or a real tracker's bridge) publishes.
#include <cstdint>

#include "juggler/dds/domain.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/dds/sample_check.hpp"

namespace juggler::dds {

/// Publishes `BallObservation` samples (idl/ball.idl) as tracker `params.tracker_id`, with the QoS
/// the reader expects (best effort, keep last 1). The instance (one per tracker id) is registered
/// once in configure(), so publish() does not allocate inside Cyclone's write path.
class DdsBallPublisher {
 public:
  explicit DdsBallPublisher(const DdsParams& params);
  ~DdsBallPublisher();
  DdsBallPublisher(const DdsBallPublisher&) = delete;
  DdsBallPublisher& operator=(const DdsBallPublisher&) = delete;

  /// Creates domain, participant, topic and writer and registers the instance. Main thread only;
  /// allocates, blocks briefly; throws std::runtime_error naming the DDS call that failed.
  void configure();
  /// Deletes what configure() created.
  void shutdown() noexcept;

  /// Writes one observation (`sample.tracker_id` is overwritten by the configured id). Any single
  /// thread; never blocks (best effort); returns false if the write failed or not configured.
  [[nodiscard]] bool publish(RawBallSample sample) noexcept;
  /// Readers matched so far.
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;
  [[nodiscard]] std::uint64_t published() const noexcept { return published_; }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_; }

 private:
  DdsParams params_;
  TopicEndpoint endpoint_;
  std::int32_t writer_ = 0;
  std::uint64_t instance_ = 0;  // dds_instance_handle_t
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace juggler::dds
