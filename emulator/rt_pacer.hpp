#pragma once
// Paces the emulator's loop against the wall clock: absolute deadlines on CLOCK_MONOTONIC, slept
// to with clock_nanosleep(TIMER_ABSTIME), so errors never accumulate. A deadline already missed by
// a whole period or more is skipped and counted, never caught up by running faster than real time.
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::emu {

/// CLOCK_MONOTONIC now (ns). Any thread; never blocks or allocates.
[[nodiscard]] hal::Nanos monotonic_now_ns() noexcept;

/// Sleeps until CLOCK_MONOTONIC reaches `t_ns` (returns at once if it has). Restarts after EINTR.
void sleep_until_ns(hal::Nanos t_ns) noexcept;

struct PacerStats {
  std::uint64_t periods = 0;   ///< deadlines woken for
  std::uint64_t missed = 0;    ///< deadlines skipped because the loop was a period or more late
  hal::Nanos late_max_ns = 0;  ///< worst wake-up after its deadline
  hal::Nanos late_sum_ns = 0;  ///< for the mean
};

class RealTimePacer {
 public:
  /// Throws std::invalid_argument for a period <= 0.
  explicit RealTimePacer(hal::Nanos period_ns);

  /// Anchors the schedule: deadline k is `start + k * period`. Returns the start time.
  hal::Nanos start() noexcept;

  /// The deadline the next `wait` sleeps to (CLOCK_MONOTONIC ns).
  [[nodiscard]] hal::Nanos next_deadline_ns() const noexcept { return next_ns_; }

  /// Sleeps until the next deadline and returns it. If the loop reaches `wait` a whole period or
  /// more after that deadline, the deadlines that have passed are skipped (counted in `missed`)
  /// and it returns at once with the latest passed one, so the loop stays on the schedule without
  /// running faster than real time. Never allocates.
  hal::Nanos wait() noexcept;

  /// Deadlines since `start` that the loop executed (periods) -- the emulated time is
  /// `periods * period` even when some were missed.
  [[nodiscard]] const PacerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] hal::Nanos period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] hal::Nanos start_ns() const noexcept { return start_ns_; }

 private:
  hal::Nanos period_ns_;
  hal::Nanos start_ns_ = 0;
  hal::Nanos next_ns_ = 0;
  PacerStats stats_;
};

}  // namespace juggler::emu
