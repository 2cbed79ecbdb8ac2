#pragma once
// The simulated ball tracker: a camera that samples the true ball at its own rate, with noise,
// dropouts and latency.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <random>
#include <span>

#include "juggler/hal/fields.hpp"
#include "juggler/hal/interfaces.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::sim {

/// Counters of what the camera did, for tests and telemetry.
struct CameraStats {
  std::uint64_t captures = 0;    ///< nominal capture times reached (delivered + dropped)
  std::uint64_t dropped = 0;     ///< samples lost on purpose (dropout)
  std::uint64_t overflowed = 0;  ///< samples lost because nobody polled (queue full; oldest lost)
  std::uint64_t delivered = 0;   ///< samples handed out by poll
};

/// The fields the summaries report (`sim_camera_*`, the emulator's `camera_*`), as `f(name,
/// value)`; not for the loop.
template <class F>
void for_each_field(const CameraStats& c, F&& f) {
  hal::named_fields<"captures dropouts">(f, c.captures, c.dropped);
}

class SimCamera final : public hal::BallSource {
 public:
  /// Samples the delivery queue holds (in flight or not yet polled); 200 Hz with 10 ms latency
  /// keeps two in flight, so this covers about five seconds without a poll.
  static constexpr std::size_t kCapacity = 1024;

  /// `clock` gives "now" for delivery; it must outlive the camera. Seeded from `seed`
  /// (std::mt19937_64), so the noise and the dropouts repeat exactly. Throws
  /// std::invalid_argument for a non-positive rate or negative latency/noise.
  SimCamera(const CameraParams& params, std::uint64_t seed, const hal::Clock& clock);

  /// Called by the arm after every plant step with that step's time and the true ball centre
  /// (world frame, m). Captures when `t_ns` has reached the next nominal capture time
  /// (k / rate_hz), stamping the capture with `t_ns`; at most one capture per call. Never
  /// allocates.
  void on_step(hal::Nanos t_ns, const Eigen::Vector3d& ball_position_m) noexcept;

  /// Moves the samples whose delivery time (capture + latency) is at or before the clock's now
  /// into `out`, oldest first; returns how many. Loop thread only; never blocks or allocates.
  [[nodiscard]] int poll(std::span<hal::BallObservation> out) noexcept override;

  [[nodiscard]] const CameraStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const CameraParams& params() const noexcept { return params_; }

 private:
  struct InFlight {
    hal::Nanos deliver_ns;
    hal::BallObservation obs;
  };
  double uniform() noexcept;   // [0, 1), 53 bits
  double gaussian() noexcept;  // standard normal (Box-Muller)

  CameraParams params_;
  const hal::Clock& clock_;
  std::mt19937_64 rng_;
  hal::Nanos latency_ns_ = 0;
  std::uint64_t next_capture_index_ = 0;  // k of the next nominal capture time k / rate
  std::uint32_t seq_ = 0;                 // last sequence number used
  std::array<InFlight, kCapacity> ring_{};
  std::size_t head_ = 0;  // oldest
  std::size_t count_ = 0;
  CameraStats stats_;
};

}  // namespace juggler::sim
