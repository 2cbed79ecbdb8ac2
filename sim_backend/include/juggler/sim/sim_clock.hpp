#pragma once
// Lock-step simulated time for the HAL.
#include <atomic>

#include "juggler/hal/interfaces.hpp"

namespace juggler::sim {

/// The HAL clock of the `sim` deployment: simulated nanoseconds, advanced by `SimArm` when it
/// steps the plant. Nothing else moves it, so a run is as fast as the machine and reproducible.
class SimClock final : public hal::Clock {
 public:
  /// Simulated time (ns). Any thread (a relaxed atomic read); never blocks or allocates.
  [[nodiscard]] hal::Nanos now() const noexcept override {
    return now_ns_.load(std::memory_order_relaxed);
  }
  /// Sets the time (ns). The arm's thread only; `t_ns` must not go backwards.
  void set(hal::Nanos t_ns) noexcept { now_ns_.store(t_ns, std::memory_order_relaxed); }

 private:
  std::atomic<hal::Nanos> now_ns_{0};
};

}  // namespace juggler::sim
