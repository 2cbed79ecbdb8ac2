#pragma once
// The HAL clock of the hil and lab deployments and of the tools beside them: CLOCK_MONOTONIC in
// nanoseconds, the clock of the kernel's receive stamps (SO_TIMESTAMPNS) and of the trackers'
// capture stamps.
#include <ctime>

#include "juggler/hal/interfaces.hpp"

namespace juggler::platform {

class MonotonicClock final : public hal::Clock {
 public:
  /// CLOCK_MONOTONIC (ns). Any thread; never blocks or allocates.
  [[nodiscard]] hal::Nanos now() const noexcept override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<hal::Nanos>(ts.tv_sec) * hal::kNanosPerSecond + ts.tv_nsec;
  }
};

}  // namespace juggler::platform
