#pragma once
// Which control cycles the state publisher sends at its configured rate (pure; no DDS).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::dds {

/// Picks cycles out of a stream stamped on the HAL clock at `rate_hz`: the first cycle, then the
/// first cycle at or after each whole period after it, so a 1 kHz loop at 50 Hz gives every 20th
/// cycle and a late or missed cycle shifts none of the later picks. After a gap of a period or
/// more (rows the telemetry ring dropped, a stalled loop) the next cycle is picked and the
/// schedule restarts from it: no burst to catch up. A stamp more than two periods behind the
/// schedule (a clock that stepped back) is picked and restarts it too. Above the loop's rate every
/// cycle is picked; `rate_hz` <= 0 picks none. Any thread; never blocks or allocates.
class StateDecimator {
 public:
  explicit StateDecimator(double rate_hz) noexcept
      : period_ns_(rate_hz > 0.0
                       ? static_cast<hal::Nanos>(std::llround(std::min(1e9 / rate_hz, 1e18)))
                       : 0) {}

  /// True if the cycle stamped `stamp_ns` is to be published.
  [[nodiscard]] bool take(hal::Nanos stamp_ns) noexcept {
    if (period_ns_ <= 0) return false;
    if (started_ && stamp_ns < next_ns_ && stamp_ns >= next_ns_ - 2 * period_ns_) return false;
    const bool on_schedule = started_ && stamp_ns >= next_ns_ && stamp_ns - next_ns_ < period_ns_;
    next_ns_ = (on_schedule ? next_ns_ : stamp_ns) + period_ns_;
    started_ = true;
    return true;
  }

  /// The spacing of the picks (ns); 0 when off.
  [[nodiscard]] hal::Nanos period_ns() const noexcept { return period_ns_; }

 private:
  hal::Nanos period_ns_;
  hal::Nanos next_ns_ = 0;
  bool started_ = false;
};

}  // namespace juggler::dds
