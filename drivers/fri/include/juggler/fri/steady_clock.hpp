#pragma once
// The HAL clock for the hil and lab deployments: CLOCK_MONOTONIC in nanoseconds.
#include <ctime>

#include "juggler/hal/interfaces.hpp"

namespace juggler::fri {

class SteadyClock final : public hal::Clock {
 public:
  /// CLOCK_MONOTONIC (ns). Any thread; never blocks or allocates.
  [[nodiscard]] hal::Nanos now() const noexcept override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<hal::Nanos>(ts.tv_sec) * hal::kNanosPerSecond + ts.tv_nsec;
  }
};

}  // namespace juggler::fri
