#pragma once
// The tracker side of the CAN ball protocol: what juggler-emulator (ball_transport: can) and
// `juggler-can-ball send` put on the bus, through the one encoder (codec.hpp).
#include <cstdint>

#include "juggler/can/codec.hpp"
#include "juggler/can/params.hpp"
#include "juggler/can/socket.hpp"

namespace juggler::can {

/// Sends each sample as its two frames (BallPos, then BallStatus) as tracker `params.tracker_id`,
/// with its own alive counter (+1 per sample, wrapping at 256).
class CanBallPublisher {
 public:
  explicit CanBallPublisher(const CanPublisherParams& params);

  /// Opens a send-only socket on the interface. Main thread only; throws std::runtime_error with
  /// one line (`IF: no such interface`, `IF: is down`, ...).
  void configure();
  void shutdown() noexcept { socket_.close(); }

  /// Encodes and queues one sample (its tracker id and counter are the publisher's). Any single
  /// thread; never blocks or allocates. False when not configured or a frame could not be queued
  /// (the interface's queue full, or down): counted in failed(); the counter still advances, so
  /// the receiver sees the loss.
  [[nodiscard]] bool publish(TrackerSample sample) noexcept;
  /// The counter of the next sample (a tracker restart sets it back to 0).
  void set_next_counter(std::uint8_t counter) noexcept { counter_ = counter; }
  [[nodiscard]] std::uint8_t next_counter() const noexcept { return counter_; }

  [[nodiscard]] std::uint64_t published() const noexcept { return published_; }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_; }
  [[nodiscard]] const CanPublisherParams& params() const noexcept { return params_; }

 private:
  CanPublisherParams params_;
  CanSocket socket_;
  std::uint8_t counter_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace juggler::can
